"""Pictures of a trial, headless: GIF frames while it runs, a final PNG with the goal regions.

Pictures that explain themselves: every frame has a caption (step k of N, the primitive, each
pad's friction state) and a legend, the goal regions drawn on the object, the pads' measured
contacts filled and the plan's predicted contacts for the step being run outlined, the camera
follows the hand and the object (a dropped object stays in view) from the side away from the
arm, with the arm ghosted where it would hide the grasp, and a failed run ends on "DROPPED at
step k".
Colours come from `vftwin.palette`, as in every other picture.

TinyRenderer works in DIRECT mode. Frames and pictures are encoded in memory and written with
`atomic_write_bytes`.
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as pb
from PIL import Image, ImageDraw, ImageFont

from vftwin import palette
from vftwin.schemas.measured import MeasuredState
from vftwin.schemas.plan import PlanFile, Snapshot
from vftwin.storage import atomic_write_bytes
from vftwin.twin.grasp_frames import SIDES
from vftwin.twin.measure import measure_state
from vftwin.twin.world import World

GOAL_RGBA = palette.rgba(palette.GOAL, 0.55)
CONTACT_RGBA = palette.rgba(palette.MEASURED, 0.6)
CAPTION_H = 64  # px: the caption band under the scene
# a GIF frame's legend: the prediction is the step's target, outlined; the contact now, filled
# (the pads' colours are in the line above it: "left pad low", "right pad high")
FRAME_LEGEND = ["goal region", "predicted contact", "measured contact"]
DROP_HOLD_FRAMES = 6  # a dropped run's GIF holds its last frame, labelled, this many frames


def _font(size: int) -> Any:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: the bitmap font, one size
        return ImageFont.load_default()


@dataclass
class Camera:
    """A camera looking at `target` from azimuth `azimuth` (rad, from +x toward +y) and
    `elevation` above the horizon, `distance` away. The default looks from the fingertips'
    side (+x, the hand's distal direction in the twin), so the arm is behind the hand."""

    width: int = 480
    height: int = 360
    distance: float = 0.30
    azimuth: float = math.radians(35.0)
    elevation: float = math.radians(28.0)
    fov: float = 45.0  # deg, vertical
    ghosted: int = 0  # snapshots that needed the arm drawn see-through (a second render)

    def eye(self, target: np.ndarray) -> np.ndarray:
        d = np.array([math.cos(self.elevation) * math.cos(self.azimuth),
                      math.cos(self.elevation) * math.sin(self.azimuth),
                      math.sin(self.elevation)])
        return np.asarray(target, dtype=float) + self.distance * d

    def matrices(self, target: np.ndarray, client: int) -> tuple[list[float], list[float]]:
        view = pb.computeViewMatrix(self.eye(target).tolist(), np.asarray(target).tolist(),
                                    [0, 0, 1], physicsClientId=client)
        proj = pb.computeProjectionMatrixFOV(self.fov, self.width / self.height, 0.01, 3.0,
                                             physicsClientId=client)
        return view, proj

    def snapshot(self, world: World, target: np.ndarray, segmentation: bool = False
                 ) -> tuple[Image.Image, Any, Any, np.ndarray | None]:
        """The picture, its view and projection matrices, and (if asked) the body id of
        every pixel (-1: nothing)."""
        view, proj = self.matrices(target, world.client)
        flags = 0 if segmentation else pb.ER_NO_SEGMENTATION_MASK
        _, _, rgba, _, seg = pb.getCameraImage(
            self.width, self.height, view, proj, renderer=pb.ER_TINY_RENDERER, flags=flags,
            physicsClientId=world.client)
        arr = np.reshape(np.asarray(rgba, dtype=np.uint8), (self.height, self.width, 4))
        ids = None
        if segmentation:
            raw = np.reshape(np.asarray(seg, dtype=np.int64), (self.height, self.width))
            ids = np.where(raw < 0, -1, raw & ((1 << 24) - 1))
        return Image.fromarray(arr[:, :, :3].copy()), view, proj, ids


ARM_OPACITY = 0.3  # the arm drawn see-through where it would cover the hand or the object


def grasp_box(world: World, view: Any, proj: Any, w: int, h: int) -> tuple[int, int, int, int]:
    """The screen rectangle (x0, y0, x1, y1) of the grasp: the object, where the pads touch
    it (the fingers' far ends and the palm may hide behind the arm)."""
    c = world.client
    boxes = [pb.getAABB(world.object_id, -1, physicsClientId=c)]
    corners = np.array([[b[i][0], b[j][1], b[k][2]] for b in boxes
                        for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    xy = np.array(project(corners, view, proj, w, h))
    x0, y0 = np.clip(np.floor(xy.min(axis=0)), 0, [w, h]).astype(int)
    x1, y1 = np.clip(np.ceil(xy.max(axis=0)), 0, [w, h]).astype(int)
    return int(x0), int(y0), int(x1), int(y1)


def ghosted_snapshot(cam: Camera, world: World, target: np.ndarray, always: bool = False
                     ) -> tuple[Image.Image, Any, Any]:
    """A snapshot in which the Panda never hides the grasp: where its pixels cover the
    object or the pads, the scene is rendered again without the arm's visual copy
    (visual-only bodies: the physics never sees them) and the arm blended over it
    see-through (`always`: wherever the arm is drawn). Most GIF frames need only the one
    render: the camera looks from the side away from the arm."""
    bodies = world.driver.visual_bodies()
    full, view, proj, ids = cam.snapshot(world, target, segmentation=bool(bodies))
    if not bodies or ids is None:
        return full, view, proj
    arm_px = np.isin(ids, bodies)
    x0, y0, x1, y1 = grasp_box(world, view, proj, cam.width, cam.height)
    if not always and not arm_px[y0:y1, x0:x1].any():
        return full, view, proj
    cam.ghosted += 1
    c = world.client
    poses = [pb.getBasePositionAndOrientation(b, physicsClientId=c) for b in bodies]
    for b in bodies:
        pb.resetBasePositionAndOrientation(b, (0, 0, -50.0), (0, 0, 0, 1), physicsClientId=c)
    try:
        bare, _, _, _ = cam.snapshot(world, target)
    finally:
        for b, (pos, orn) in zip(bodies, poses, strict=True):
            pb.resetBasePositionAndOrientation(b, pos, orn, physicsClientId=c)
    f = np.asarray(full, dtype=np.float32)
    g = np.asarray(bare, dtype=np.float32)
    out = np.where(arm_px[:, :, None], ARM_OPACITY * f + (1 - ARM_OPACITY) * g, g)
    return Image.fromarray(out.astype(np.uint8)), view, proj


def project(points: np.ndarray, view: Any, proj: Any, w: int, h: int) -> list[tuple[float, float]]:
    V = np.array(view).reshape(4, 4).T
    P = np.array(proj).reshape(4, 4).T
    hom = np.column_stack([points, np.ones(len(points))])
    clip = (P @ V @ hom.T).T
    ndc = clip[:, :3] / clip[:, 3:4]
    return [((x + 1) / 2 * w, (1 - y) / 2 * h) for x, y in ndc[:, :2]]


def arm_points(world: World) -> np.ndarray:
    """World positions of the Panda's links as drawn (none for the floating hand)."""
    return world.driver.drawn_points(world)


def away_from_arm(world: World, default: float = math.radians(35.0)) -> float:
    """A camera azimuth on the side of the object away from the arm (turned 35 deg so both
    pads show): the arm is then behind the hand and cannot hide the grasp."""
    pts = arm_points(world)
    if len(pts) == 0:
        return default
    d = world.object_pose().t[:2] - pts.mean(axis=0)[:2]
    if float(np.linalg.norm(d)) < 1e-6:
        return default
    return math.atan2(float(d[1]), float(d[0])) + math.radians(35.0)


def frame_target(world: World) -> tuple[np.ndarray, float]:
    """Where to look and from how far so that the object and the palm are both in view."""
    o = world.object_pose().t
    h = world.hand_pose().t
    sep = float(np.linalg.norm(o - h))
    return 0.6 * o + 0.4 * h, float(np.clip(0.16 + 1.5 * sep, 0.22, 0.9))


def paint_scene(world: World) -> None:
    """Palette colours on the twin's bodies: the pads by friction state, the object neutral
    (blue is the goal regions' colour)."""
    c = world.client
    for side, link in world.pad.items():
        pb.changeVisualShape(world.hand_id, link,
                             rgbaColor=palette.rgb01(palette.pad(world.pad_state.get(side))),
                             physicsClientId=c)
    pb.changeVisualShape(world.object_id, -1, rgbaColor=palette.rgb01(palette.BODY),
                         physicsClientId=c)


def draw_goals(img: Image.Image, world: World, goals: list[str], view: Any, proj: Any,
               eye: np.ndarray) -> Image.Image:
    """The goal regions on the faces that look at the camera, half transparent."""
    over = Image.new("RGBA", img.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(over)
    op = world.object_pose()
    obj = world.obj
    for g in goals:
        reg = obj.regions.get(g)
        if reg is None:
            continue
        pts = op.apply(obj.region_3d(reg))
        n = op.R @ obj.faces[reg.face].normal
        if float(n @ (eye - pts.mean(axis=0))) <= 0:
            continue  # on the far side of the object
        draw.polygon(project(pts, view, proj, img.width, img.height), fill=GOAL_RGBA,
                     outline=palette.rgba(palette.GOAL))
    return Image.alpha_composite(img.convert("RGBA"), over)


def draw_contacts(img: Image.Image, world: World, view: Any, proj: Any, cam: Camera,
                  measured: MeasuredState | None, predicted: Snapshot | None = None
                  ) -> Image.Image:
    """The pads' contacts on the object: the measured footprints filled, the predicted
    contact regions (the plan's, for the step being run) outlined, each on its face where
    the twin has the object now."""
    over = Image.new("RGBA", img.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(over)
    op = world.object_pose()
    obj = world.obj

    def face_points(face: str, coords: Any) -> list[tuple[float, float]]:
        pts = op.apply(obj.faces[face].to_3d(np.asarray(coords, dtype=float)))
        return project(pts, view, proj, cam.width, cam.height)

    if measured is not None:
        for side in SIDES:
            f = measured.fingers.side(side)
            poly = f.footprint_region
            if f.face is None or poly is None or poly.is_empty or f.face not in obj.faces:
                continue
            draw.polygon(face_points(f.face, poly.exterior.coords[:-1]), fill=CONTACT_RGBA,
                         outline=palette.rgba(palette.MEASURED))
    if predicted is not None:
        for side in SIDES:
            pc = predicted.contact.side(side)
            if len(pc.polygon) < 3 or pc.face not in obj.faces:
                continue
            pts = face_points(pc.face, pc.polygon)
            draw.line(pts + pts[:1], fill=palette.rgba(palette.PREDICTED), width=3)
    return Image.alpha_composite(img.convert("RGBA"), over)


def _swatch(draw: ImageDraw.ImageDraw, x: float, y: float, colour: str, label: str,
            font: Any) -> float:
    draw.rectangle((x, y + 2, x + 14, y + 14), fill=palette.rgb(colour), outline=(60, 60, 60))
    draw.text((x + 18, y), label, fill=(30, 30, 30), font=font)
    return x + 24 + draw.textlength(label, font=font)


def captioned(scene: Image.Image, lines: list[str], pads: dict[str, str] | None,
              legend: list[str], banner: str | None = None) -> Image.Image:
    """`scene` with a caption band under it: the lines, the pads' states, the legend; a red
    banner across the scene (DROPPED ...) if given."""
    w, h = scene.size
    out = Image.new("RGB", (w, h + CAPTION_H), (250, 250, 250))
    out.paste(scene.convert("RGB"), (0, 0))
    draw = ImageDraw.Draw(out)
    big, small = _font(15), _font(12)
    draw.text((6, h + 4), lines[0] if lines else "", fill=(0, 0, 0), font=big)
    x = 6.0
    y = h + 24
    if pads:
        for side in ("left", "right"):
            st = pads.get(side, "?")
            x = _swatch(draw, x, y, palette.pad(st), f"{side} pad {st}", small)
    for extra in lines[1:]:
        draw.text((x, y), extra, fill=(30, 30, 30), font=small)
        x += 12 + draw.textlength(extra, font=small)
    x, y = 6.0, h + 44
    for key in legend:
        x = _swatch(draw, x, y, palette.LEGEND[key], key, small)
    if banner:
        f = _font(max(18, w // 20))
        tw = draw.textlength(banner, font=f)
        bh = f.size + 12 if hasattr(f, "size") else 28
        draw.rectangle((0, 8, w, 8 + bh), fill=palette.rgb(palette.DROPPED))
        draw.text(((w - tw) / 2, 13), banner, fill=(255, 255, 255), font=f)
    return out


@dataclass
class Recorder:
    """Captures a GIF frame every `every_s` of sim time and a final annotated PNG.

    Pass `recorder.chain(progress)` as `run_trial`'s progress callback so that the frames know
    which step they show, and the plan's goals as `goals` so that the frames draw them."""

    gif_path: Path | None = None
    png_path: Path | None = None
    every_s: float = 0.2
    camera: Camera = field(default_factory=Camera)
    frames: list[Image.Image] = field(default_factory=list)
    goals: list[str] = field(default_factory=list)
    # the plan's predicted grasp: [start, after step 1, ...] (empty: frames show no prediction)
    predicted: list[Snapshot] = field(default_factory=list)
    step: tuple[int, int, str] = (0, 0, "grasp")
    _next: float = 0.0
    _target: np.ndarray | None = None
    _distance: float | None = None
    _azimuth: float | None = None

    def progress(self, i: int, n: int, what: str) -> None:
        self.step = (i, n, what)

    def chain(self, other: Callable[[int, int, str], None] | None
              ) -> Callable[[int, int, str], None]:
        def both(i: int, n: int, what: str) -> None:
            self.progress(i, n, what)
            if other is not None:
                other(i, n, what)

        return both

    def attach(self, world: World) -> None:
        if self.gif_path is not None:
            world.on_tick.append(self._tick)

    def _caption(self) -> str:
        i, n, what = self.step
        return f"step {i} of {n}: {what}" if i else f"start grasp ({n} steps)" if n else "grasp"

    def _tick(self, world: World) -> None:
        if world.time_s + 1e-9 >= self._next:
            self._next += self.every_s
            target, dist = frame_target(world)
            if self._target is None or self._distance is None:
                self._target, self._distance = target, dist
            else:  # smoothed, so the picture does not jitter
                self._target = 0.7 * self._target + 0.3 * target
                self._distance = 0.8 * self._distance + 0.2 * dist
            self.camera.distance = self._distance
            az = away_from_arm(world)
            if self._azimuth is not None:  # smoothed along the shorter way round
                az = self._azimuth + 0.3 * math.remainder(az - self._azimuth, 2 * math.pi)
            self._azimuth = self.camera.azimuth = az
            paint_scene(world)
            img, view, proj = ghosted_snapshot(self.camera, world, self._target)
            img = draw_goals(img, world, self.goals, view, proj, self.camera.eye(self._target))
            i = self.step[0]
            target_state = self.predicted[i] if 0 <= i < len(self.predicted) else None
            img = draw_contacts(img, world, view, proj, self.camera, measure_state(world),
                                target_state)
            self.frames.append(captioned(img, [self._caption()], dict(world.pad_state),
                                         FRAME_LEGEND if self.predicted else
                                         [k for k in FRAME_LEGEND if k != "predicted contact"]))

    def finish(self, world: World, plan: PlanFile, measured: MeasuredState | None
               ) -> None:
        dropped = _dropped(measured)
        banner = f"DROPPED at step {self.step[0]}" if dropped else None
        if self.gif_path is not None and self.frames:
            frames = list(self.frames)
            if banner:
                last = frames[-1]
                labelled = captioned(last.crop((0, 0, last.width, last.height - CAPTION_H)),
                                     [self._caption()], dict(world.pad_state),
                                     ["goal region", "pad high friction", "pad low friction"],
                                     banner=banner)
                frames += [labelled] * DROP_HOLD_FRAMES
            buf = io.BytesIO()
            frames[0].save(buf, format="GIF", save_all=True, append_images=frames[1:],
                           duration=int(self.every_s * 1000), loop=0)
            atomic_write_bytes(self.gif_path, buf.getvalue())
        if self.png_path is not None:
            atomic_write_bytes(self.png_path, final_picture(world, plan, measured,
                                                            step=self.step, banner=banner))


def plan_snapshots(plan: PlanFile | dict[str, Any]) -> list[Snapshot]:
    """A plan's predicted grasp before its first step and after each (Recorder.predicted)."""
    rec = plan if isinstance(plan, PlanFile) else PlanFile.model_validate(plan)
    return [rec.start, *(s.after for s in rec.steps)]


def _dropped(measured: MeasuredState | None) -> bool:
    return measured is not None and measured.lost_contact() is not None


def final_picture(world: World, plan: PlanFile, measured: MeasuredState | None,
                  camera: Camera | None = None, step: tuple[int, int, str] | None = None,
                  banner: str | None = None) -> bytes:
    """PNG of the final grasp: goal regions and the measured pad contacts drawn on the object,
    a caption (the last step, the pads' states), a legend, and the banner of a dropped run."""
    target, dist = frame_target(world)
    cam = camera or Camera(width=720, height=540, distance=max(0.18, 0.8 * dist),
                           azimuth=away_from_arm(world))
    paint_scene(world)
    img, view, proj = ghosted_snapshot(cam, world, target, always=True)
    eye = cam.eye(target)
    img = draw_goals(img, world, list(plan.goals), view, proj, eye)
    fingers = {s: measured.fingers.side(s) for s in SIDES} if measured is not None else {}
    out = draw_contacts(img, world, view, proj, cam, measured)
    i, n, what = step or (len(plan.steps), len(plan.steps), "")
    head = (f"final grasp after step {i} of {n}" + (f" ({what})" if what else "")
            if not banner else f"after step {i} of {n} ({what})")
    faces = ", ".join(f"{s} pad on face {f.face}" if f.face is not None
                      else f"{s} pad off the object" for s, f in fingers.items())
    pads = dict(world.pad_state)
    pic = captioned(out, [head, faces] if faces else [head], pads,
                    ["goal region", "measured contact", "pad high friction", "pad low friction"],
                    banner=banner)
    buf = io.BytesIO()
    pic.save(buf, format="PNG")
    return buf.getvalue()
