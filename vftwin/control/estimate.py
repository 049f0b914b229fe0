"""State estimation: from a measured state (docs/formats.md, "Measured state") to the
planner's grasp state, with the residual of the fit.

What is read: per pad the face it touches, its finger angle `theta`, `d` and `z`, its
footprint on the face (face frame, m); and the object's rotation in the hand frame. The
distal direction is the left finger's direction e(theta_left) = (cos, sin, 0) in the hand
frame (MODEL.md §2; vftwin/twin/grasp_frames.py), turned into the object frame and projected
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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from shapely.geometry import Polygon

from vftwin.errors import InputError
from vftwin.model.grasp import SIDES, GraspSpace, GraspState, rnd
from vftwin.model.objects import ObjectModel, StartGrasp
from vftwin.schemas.measured import MeasuredState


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
    from pydantic import ValidationError

    try:
        return MeasuredState.model_validate(data)
    except ValidationError as e:
        err = e.errors()[0]
        loc = ".".join(str(x) for x in err["loc"])
        raise InputError(f"{loc}: {err['msg']}", where) from None


def footprint_overlap(obj: ObjectModel, goals: list[str], face: str | None,
                      footprint: list[list[float]] | None) -> float:
    """area(footprint & best goal region on its face) / area(footprint): the paper's metric."""
    if face is None or not footprint or len(footprint) < 3:
        return 0.0
    poly = Polygon(footprint)
    if not poly.is_valid:
        poly = poly.buffer(0)
    if poly.area <= 0:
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
    fl, fr = m.fingers.left, m.fingers.right
    overlap = {side: footprint_overlap(obj, goals, f.face, f.footprint)
               for side, f in (("left", fl), ("right", fr))}
    for side, f in (("left", fl), ("right", fr)):
        if f.face is None:
            return Estimate(None, None, {}, overlap, f"the {side} pad touches no face")
        if f.face not in obj.faces:
            raise InputError(f"fingers.{side}.face: {f.face!r} is not a face of {obj.name}",
                             "measured state")
        if f.d is None or f.z is None:
            raise InputError(f"fingers.{side}: a contact needs d and z (m)", "measured state")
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
        fp = footprints[side]
        c = space.contact(s.grasp, side, s.d(side), s.z)
        if not fp or len(fp) < 3 or c.area <= 0:
            continue
        a, b = Polygon(fp).centroid, c.polygon.centroid
        worst = max(worst, float(math.hypot(a.x - b.x, a.y - b.y)))
    return worst
