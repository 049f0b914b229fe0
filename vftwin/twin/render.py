"""Pictures of a trial, headless: GIF frames while it runs, a final PNG with the goal regions.

TinyRenderer works in DIRECT mode. Frames and pictures are encoded in memory and written with
`atomic_write_bytes`.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as pb
from PIL import Image, ImageDraw

from vftwin.storage import atomic_write_bytes
from vftwin.twin.world import World

GOAL_RGBA = (40, 200, 60, 110)
CONTACT_RGBA = (255, 140, 0, 150)


@dataclass
class Camera:
    width: int = 320
    height: int = 240
    distance: float = 0.32
    yaw: float = 50.0  # deg
    pitch: float = -30.0  # deg
    fov: float = 50.0

    def matrices(self, target: np.ndarray, client: int) -> tuple[list[float], list[float]]:
        view = pb.computeViewMatrixFromYawPitchRoll(
            target.tolist(), self.distance, self.yaw, self.pitch, 0.0, 2, physicsClientId=client)
        proj = pb.computeProjectionMatrixFOV(self.fov, self.width / self.height, 0.01, 3.0,
                                             physicsClientId=client)
        return view, proj

    def snapshot(self, world: World, target: np.ndarray) -> tuple[Image.Image, Any, Any]:
        view, proj = self.matrices(target, world.client)
        _, _, rgba, _, _ = pb.getCameraImage(
            self.width, self.height, view, proj, renderer=pb.ER_TINY_RENDERER,
            physicsClientId=world.client)
        arr = np.reshape(np.asarray(rgba, dtype=np.uint8), (self.height, self.width, 4))
        return Image.fromarray(arr[:, :, :3].copy()), view, proj


def project(points: np.ndarray, view: Any, proj: Any, w: int, h: int) -> list[tuple[float, float]]:
    V = np.array(view).reshape(4, 4).T
    P = np.array(proj).reshape(4, 4).T
    hom = np.column_stack([points, np.ones(len(points))])
    clip = (P @ V @ hom.T).T
    ndc = clip[:, :3] / clip[:, 3:4]
    return [((x + 1) / 2 * w, (1 - y) / 2 * h) for x, y in ndc[:, :2]]


@dataclass
class Recorder:
    """Captures a GIF frame every `every_s` of sim time and a final annotated PNG."""

    gif_path: Path | None = None
    png_path: Path | None = None
    every_s: float = 0.2
    camera: Camera = field(default_factory=Camera)
    frames: list[Image.Image] = field(default_factory=list)
    _next: float = 0.0

    def attach(self, world: World) -> None:
        if self.gif_path is not None:
            world.on_tick.append(self._tick)

    def _tick(self, world: World) -> None:
        if world.time_s + 1e-9 >= self._next:
            self._next += self.every_s
            img, _, _ = self.camera.snapshot(world, world.object_pose().t)
            self.frames.append(img)

    def finish(self, world: World, plan: dict[str, Any], measured: dict[str, Any] | None) -> None:
        if self.gif_path is not None and self.frames:
            buf = io.BytesIO()
            self.frames[0].save(buf, format="GIF", save_all=True, append_images=self.frames[1:],
                                duration=int(self.every_s * 1000), loop=0)
            atomic_write_bytes(self.gif_path, buf.getvalue())
        if self.png_path is not None:
            atomic_write_bytes(self.png_path, final_picture(world, plan, measured))


def final_picture(world: World, plan: dict[str, Any], measured: dict[str, Any] | None,
                  camera: Camera | None = None) -> bytes:
    """640x480 PNG of the final grasp, goal regions (green) and measured contacts (orange)."""
    cam = camera or Camera(width=640, height=480, distance=0.25)
    op = world.object_pose()
    img, view, proj = cam.snapshot(world, op.t)
    over = Image.new("RGBA", img.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(over)
    obj = world.obj
    for g in plan.get("goals", []):
        reg = obj.regions[g]
        pts = op.apply(obj.region_3d(reg))
        xy = project(pts, view, proj, cam.width, cam.height)
        draw.polygon(xy, fill=GOAL_RGBA, outline=(20, 120, 30, 255))
    for f in (measured or {}).get("fingers", {}).values():
        poly = f.get("_footprint")
        if f.get("face") is None or poly is None or poly.is_empty:
            continue
        face = obj.faces[f["face"]]
        pts = op.apply(face.to_3d(np.asarray(poly.exterior.coords[:-1])))
        draw.polygon(project(pts, view, proj, cam.width, cam.height), fill=CONTACT_RGBA,
                     outline=(200, 80, 0, 255))
    draw.text((8, 8), "goal regions: green   measured pad contact: orange", fill=(0, 0, 0, 255))
    out = Image.alpha_composite(img.convert("RGBA"), over).convert("RGB")
    buf = io.BytesIO()
    out.save(buf, format="PNG")
    return buf.getvalue()
