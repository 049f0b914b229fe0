"""State estimation: from a measured state (docs/formats.md, "Measured state") to the
planner's grasp state, with the residual of the fit.

What is read: per pad the face it touches, its finger angle `theta`, `d` and `z`, its
footprint on the face (face frame, m); and the object's rotation in the hand frame. The
distal direction is the left finger's direction e(theta_left) = (cos, sin, 0) in the hand
frame (docs/model.md §2; vftwin/twin/grasp_frames.py), turned into the object frame and projected
into the left face; the grasp is the planner's grasp of that face and direction (directions
within the model's face-angle tolerance are one grasp). `d_left`, `d_right`, `z` are the
measured ones; `z` is the left pad's (both pads share one z in the model).

The residual says how far the measurement is from the state the planner now represents:
`position_m`, the largest distance between a measured footprint's centroid and the model's
contact region's centroid at the estimated state; `angle_rad`, the angle between the measured
distal direction and the grasp's (a direction within 5° of a grasp the planner already has,
the start's or one its rotations reach, is that grasp); `tilt_rad`, the larger pad's tilt
against its face (the model has the faces flat on the pads). The controller snaps the
estimate onto the task's lattice before it re-plans (vftwin/control/controller.py).

Before any of that, `check_plausible` holds the measurement against the object and the hand
(a driver's report is not trusted; issue 29): the rotation is one, each touched face exists
and faces its pad, `d`, `z`, the finger angles, tilts, footprints and contact points are
where a pad touching that face can be, and the object is within the hand's reach (a dropped
one, a pad touching nothing, within DROPPED_MAX_M). Each check is a condition any real
contact meets (with CONTACT_MARGIN for sensor noise, rounded edges and the twin's size
noise), so a refusal is a measurement that cannot be: InputError, one line naming the field.
`d` is refused outside the hand's range [d_min, d_max] by more than the pad can touch the face
(its proximal edge past the fingertip, or the whole face behind the joint); a `d` between
that and the range is a state the twin measures (a face slid behind the joint under stress
noise), re-planned from the range's limit and recorded (`attempts[].clamp_m`). Lists of
points are bounded by the schema (MAX_POINTS), checked before any geometry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from shapely.geometry import Polygon

from vftwin.errors import InputError
from vftwin.model.grasp import SIDES, GraspSpace, GraspState, rnd
from vftwin.model.hand import Hand
from vftwin.model.identity import object_digest
from vftwin.model.objects import ObjectModel, StartGrasp
from vftwin.schemas.measured import MeasuredFinger, MeasuredState


@dataclass(frozen=True)
class Estimate:
    """The planner's view of a measured state. `state` is None when it has none (a pad lost
    contact, or the pads touch faces that are not opposite): `why` says which."""

    start: StartGrasp | None
    state: GraspState | None
    residual: dict[str, float] = field(default_factory=dict)
    overlap: dict[str, float] = field(default_factory=dict)  # measured footprints vs goals
    why: str | None = None

    def record(self) -> dict[str, Any]:
        s = self.start
        return {
            "state": None if s is None else {
                "left_face": s.left_face, "right_face": s.right_face,
                "distal": [rnd(x) for x in s.distal],
                "d_left": s.d_left, "d_right": s.d_right, "z": s.z},
            "residual": {k: rnd(v) for k, v in self.residual.items()},
            "overlap": {k: round(v, 6) for k, v in self.overlap.items()},
            "why": self.why,
        }


def as_measured(data: dict[str, Any] | MeasuredState, where: str = "measured state"
                ) -> MeasuredState:
    """A measured state checked against its schema (bad input: InputError naming `where`)."""
    if isinstance(data, MeasuredState):
        return data
    from vftwin.schemas.validate import parse

    return parse(MeasuredState, data, where)


ROTATION_TOL = 1e-3  # largest |R Rᵀ - I| entry and |det R - 1| of a measured rotation
CONTACT_MARGIN = 0.01  # m: how far outside a touching pad's reach a measurement may lie
REACH_MARGIN = 0.05  # m: beyond the fingers' reach and the object's size
# m: the object's origin from the hand when a pad touches nothing (a drop; a twin trial whose
# physics blew up threw an object 54 m): farther is no measurement of this world
DROPPED_MAX_M = 100.0


def _g(x: float) -> str:
    return f"{x:.4g}"


def check_plausible(m: MeasuredState, obj: ObjectModel, hand: Hand,
                    where: str = "measured state") -> None:
    """Refuse (InputError naming the field) a measured state that no grasp of `obj` by
    `hand` can produce (module docstring). Cheap: numpy on the schema's bounded lists
    (MAX_POINTS points at most), one vectorised point-to-face distance per list."""
    if m.object is not None and m.object != obj.name:
        raise InputError(f"object: the state was measured on {m.object!r}, the plan is for "
                         f"{obj.name!r}", where)
    if m.object_digest is not None and m.object_digest != object_digest(obj.spec):
        raise InputError(f"object_digest: the state was measured on another version of "
                         f"{obj.name!r} than the plan was made for ({m.object_digest}, the "
                         f"plan's is {object_digest(obj.spec)}); plan again for the object "
                         "as it is", where)
    R = np.asarray(m.object_in_hand.R, dtype=float)
    off = float(np.abs(R @ R.T - np.eye(3)).max())
    if off > ROTATION_TOL:
        raise InputError(f"object_in_hand.R is not a rotation: R·Rᵀ differs from the identity "
                         f"by {_g(off)} (at most {ROTATION_TOL:g})", where)
    det = float(np.linalg.det(R))
    if abs(det - 1.0) > ROTATION_TOL:
        raise InputError(f"object_in_hand.R is not a rotation: det R = {_g(det)} (a "
                         f"reflection; expected 1 within {ROTATION_TOL:g})", where)
    pos = np.asarray(m.object_in_hand.position, dtype=float)
    dist = float(np.linalg.norm(pos))
    if m.lost_contact() is None:
        radius = float(np.linalg.norm(obj.vertices, axis=1).max())  # origin to its corners
        reach = hand.palm_width + hand.finger_length + radius + REACH_MARGIN
        if dist > reach:
            raise InputError(f"object_in_hand.position is {_g(dist)} m from the hand, with "
                             f"both pads touching it (at most {reach:.3f} m: the fingers' "
                             f"reach and the size of {obj.name})", where)
    elif dist > DROPPED_MAX_M:
        raise InputError(f"object_in_hand.position is {_g(dist)} m from the hand (at most "
                         f"{DROPPED_MAX_M:g} m, dropped)", where)
    for side in SIDES:
        _check_finger(m.fingers.side(side), side, obj, hand, R, where)


def _check_finger(f: MeasuredFinger, side: str, obj: ObjectModel, hand: Hand, R: np.ndarray,
                  where: str) -> None:
    import shapely

    key = f"fingers.{side}"
    if not 0.0 < f.theta < math.pi:
        raise InputError(f"{key}.theta = {_g(f.theta)} rad is outside the finger's range "
                         f"(0..{math.pi:.4f} rad: pointing away from the palm)", where)
    if f.tilt_deg is not None and f.tilt_deg > 90.0:
        raise InputError(f"{key}.tilt_deg = {_g(f.tilt_deg)} deg: the face would face away "
                         "from the pad (at most 90 deg)", where)
    if f.face is None:
        return
    if f.face not in obj.faces:
        raise InputError(f"{key}.face: {f.face!r} is not a face of {obj.name} (faces: "
                         f"{', '.join(obj.faces)})", where)
    if f.d is None or f.z is None:
        raise InputError(f"{key}: a contact needs d and z (m)", where)
    face = obj.faces[str(f.face)]
    # d: the face spans [d, d + length] along the finger (its length there by R), the pad
    # [0, finger_length]; they overlap, or the pad touches no part of the face. Inside that
    # but outside [d_min, d_max] (a face slid behind the joint, measured in the twin under
    # stress noise) is a state: a re-plan starts from the limit and records `clamp_m`.
    e = R.T @ np.array([math.cos(f.theta), math.sin(f.theta), 0.0])  # finger, object frame
    along = face.vertices @ e
    length = float(along.max() - along.min())
    lo, hi = -length - CONTACT_MARGIN, hand.finger_length + CONTACT_MARGIN
    if not lo <= f.d <= hi:
        raise InputError(f"{key}.d = {_g(f.d)} m is outside the hand's range {hand.d_min:g}.."
                         f"{hand.d_max:g} m by more than a pad touching face {f.face} can be "
                         f"({lo:.3f}..{hi:.3f} m)", where)
    radius = float(np.linalg.norm(face.vertices - face.centroid, axis=1).max())
    zmax = radius + hand.pad_height / 2 + CONTACT_MARGIN
    if abs(f.z) > zmax:
        raise InputError(f"{key}.z = {_g(f.z)} m is off face {f.face} ({-zmax:.3f}.."
                         f"{zmax:.3f} m: the face's extent and half the pad)", where)
    s, c = math.sin(f.theta), math.cos(f.theta)
    pad_n = np.array([s, -c, 0.0]) if side == "left" else np.array([-s, c, 0.0])  # to the object
    facing = -float((R @ face.normal) @ pad_n)
    if facing <= 0.0:
        angle = math.degrees(math.acos(max(-1.0, min(1.0, facing))))
        raise InputError(f"{key}.face: by object_in_hand.R face {f.face} turns "
                         f"{angle:.1f} deg from the {side} pad (a face it touches faces it: "
                         "below 90 deg)", where)
    for name in ("footprint", "points"):
        pts = getattr(f, name)
        if not pts:
            continue
        dist = shapely.distance(face.polygon, shapely.points(np.asarray(pts, dtype=float)))
        i = int(np.argmax(dist))
        if float(dist[i]) > CONTACT_MARGIN:
            raise InputError(f"{key}.{name}.{i} = [{_g(pts[i][0])}, {_g(pts[i][1])}] is "
                             f"{_g(float(dist[i]))} m off face {f.face} (at most "
                             f"{CONTACT_MARGIN:g} m)", where)


def footprint_polygon(footprint: list[list[float]] | None) -> Polygon | None:
    """The footprint as a polygon of positive area, or None. One that is not a simple polygon
    (self-intersecting, vertices out of order) is its convex hull: a pad's footprint on a
    convex face is convex, and the hull is O(n log n) where shapely's repair (`buffer(0)`)
    took minutes on 20,000 points."""
    if not footprint or len(footprint) < 3:
        return None
    poly = Polygon(footprint)
    if not poly.is_valid:
        poly = poly.convex_hull
    return poly if isinstance(poly, Polygon) and poly.area > 0 else None


def footprint_overlap(obj: ObjectModel, goals: list[str], face: str | None,
                      footprint: list[list[float]] | None) -> float:
    """area(footprint & best goal region on its face) / area(footprint): the paper's metric."""
    poly = footprint_polygon(footprint) if face is not None else None
    if poly is None:
        return 0.0
    best = 0.0
    for g in goals:
        reg = obj.regions[g]
        if reg.face == face:
            best = max(best, float(poly.intersection(reg.polygon).area / poly.area))
    return best


SNAP_ANGLE = math.radians(5.0)  # a measured distal this close to a known grasp's is that grasp


def nearest_grasp(space: GraspSpace, left_face: str, distal: np.ndarray,
                  max_angle: float) -> int | None:
    """The grasp of `space` on `left_face` whose distal direction is nearest `distal`, if
    within `max_angle`: the planner's grasps (the start's and those its rotations reach) have
    exact directions, and a plan from a direction a fraction of a degree off them would open
    grasps no goal test was built for."""
    best, gid = math.cos(max_angle), None
    for g in space.grasps:
        if g.left_face == left_face:
            c = float(g.distal @ distal)
            if c > best:
                best, gid = c, g.id
    return gid


def estimate_state(obj: ObjectModel, space: GraspSpace, goals: list[str],
                   measured: dict[str, Any] | MeasuredState,
                   snap_angle: float = SNAP_ANGLE) -> Estimate:
    """The grasp state nearest to `measured` that the planner represents (module docstring):
    on a grasp `space` knows when the measured direction is within `snap_angle` of it."""
    m = as_measured(measured)
    check_plausible(m, obj, space.hand)
    fl, fr = m.fingers.left, m.fingers.right
    overlap = {side: footprint_overlap(obj, goals, f.face, f.footprint)
               for side, f in (("left", fl), ("right", fr))}
    for side, f in (("left", fl), ("right", fr)):
        if f.face is None:
            return Estimate(None, None, {}, overlap, f"the {side} pad touches no face")
    if space.opposite(str(fl.face)) != fr.face:
        return Estimate(None, None, {}, overlap,
                        f"the pads touch faces {fl.face} and {fr.face}, which are not opposite")
    R = np.asarray(m.object_in_hand.R, dtype=float)  # object -> hand
    e_hand = np.array([math.cos(fl.theta), math.sin(fl.theta), 0.0])
    n_left = obj.faces[str(fl.face)].normal
    a = R.T @ e_hand
    a = a - float(a @ n_left) * n_left
    norm = float(np.linalg.norm(a))
    if norm < 1e-9:
        return Estimate(None, None, {}, overlap, "the left finger is normal to its face")
    a /= norm
    known = nearest_grasp(space, str(fl.face), a, snap_angle)
    distal = space.grasps[known].distal if known is not None else a
    start = StartGrasp(str(fl.face), str(fr.face),
                       (float(distal[0]), float(distal[1]), float(distal[2])),
                       rnd(fl.d), rnd(fr.d if fr.d is not None else fl.d), rnd(fl.z))
    state = space.start_state(start)
    g = space.grasps[state.grasp]
    residual = {
        "position_m": _centroid_residual(space, state, {"left": fl.footprint,
                                                        "right": fr.footprint}),
        "angle_rad": float(math.acos(max(-1.0, min(1.0, float(g.distal @ a))))),
        "tilt_rad": math.radians(max(fl.tilt_deg or 0.0, fr.tilt_deg or 0.0)),
    }
    return Estimate(start, state, residual, overlap)


def _centroid_residual(space: GraspSpace, s: GraspState,
                       footprints: dict[str, list[list[float]] | None]) -> float:
    worst = 0.0
    for side in SIDES:
        fp = footprint_polygon(footprints[side])
        c = space.contact(s.grasp, side, s.d(side), s.z)
        if fp is None or c.area <= 0:
            continue
        a, b = fp.centroid, c.polygon.centroid
        worst = max(worst, float(math.hypot(a.x - b.x, a.y - b.y)))
    return worst
