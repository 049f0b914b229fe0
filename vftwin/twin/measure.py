"""What the twin reports: contact regions measured in the sim, compared with the plan's prediction.

Per pad: the face it touches (from PyBullet contact points: force-weighted vote of the contact
normals, expressed in the object frame), the contact points on that face (face 2-D frame) and
their convex hull, and the pad's *footprint*: the pad rectangle, placed where the sim has the
finger and the object, projected on that face and clipped to it. The footprint is the contact
region in the model's sense (docs/model.md §2) and drives the metrics; the contact-point hull is
reported beside it (a pad touching an edge has a footprint but a hull of zero area).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from shapely.geometry import MultiPoint, Point, Polygon

from vftwin.model.identity import object_digest
from vftwin.model.objects import ObjectModel
from vftwin.schemas.measured import MeasuredFinger, MeasuredState
from vftwin.schemas.plan import Snapshot, StepCommand
from vftwin.twin.grasp_frames import (
    SIDES,
    measure_finger,
    object_in_hand,
    pad_normal,
    rotation_angle_deg,
)
from vftwin.twin.world import World

MIN_CONTACT_FORCE = 1e-4  # N: a contact point carrying less is not a contact


def _r(x: float, nd: int = 6) -> float:
    return float(round(float(x), nd)) + 0.0


def _poly_coords(p: Any) -> list[list[float]]:
    if isinstance(p, Polygon) and not p.is_empty:
        return [[_r(x), _r(y)] for x, y in list(p.exterior.coords)[:-1]]
    return []


FACE_PLANE_TOL = 0.0015  # m: a contact point this close to a face's plane lies on that face


def identify_face(obj: ObjectModel, contacts: list[tuple[np.ndarray, np.ndarray, float]],
                  obj_pose_R: np.ndarray, pad_normal_world: np.ndarray | None = None,
                  obj_pose_t: np.ndarray | None = None, size_scale: float = 1.0
                  ) -> tuple[str | None, float]:
    """The face a pad touches: among the faces on whose plane the contact points lie, the one
    turned most squarely to the pad (its outward normal closest to minus the pad normal).
    A corner contact lies on two faces' planes and Bullet's normal there may be either face's;
    the pad's own orientation decides. Without the pad normal: the face whose normal best
    matches the force-weighted contact normals."""
    if not contacts:
        return None, 0.0
    force = sum(max(f, 0.0) for _, _, f in contacts)
    if force < MIN_CONTACT_FORCE:
        return None, force
    n = sum(max(f, 0.0) * nrm for _, nrm, f in contacts)
    n_obj = obj_pose_R.T @ (n / np.linalg.norm(n))
    if pad_normal_world is not None and obj_pose_t is not None:
        pts = (np.array([p for p, _, _ in contacts]) - obj_pose_t) @ obj_pose_R
        facing = obj_pose_R.T @ -np.asarray(pad_normal_world, dtype=float)
        cands = [f for f in obj.faces.values()
                 if np.abs(pts @ f.normal - size_scale * float(f.centroid @ f.normal)).min()
                 < FACE_PLANE_TOL]
        if cands:
            best = max(cands, key=lambda f: float(f.normal @ facing))
            return best.id, force
    best = max(obj.faces.values(), key=lambda f: float(f.normal @ n_obj))
    return best.id, force


def measure_state(world: World) -> MeasuredState:
    """The grasp as the sim has it now (the footprints' shapely geometry kept on the record)."""
    obj, hand = world.obj, world.hand
    op = world.object_pose()
    oh = world.object_in_hand()
    fingers: dict[str, MeasuredFinger] = {}
    for side in SIDES:
        cts = world.contacts(side)
        theta = world.finger_angle(side)
        pad_n = world.hand_pose().R @ pad_normal(side, theta)
        face, force = identify_face(obj, cts, op.R, pad_n, op.t, world.params.size_scale)
        rec: dict[str, Any] = {"face": face, "normal_force": _r(force, 4),
                               "n_points": len(cts), "theta": _r(theta)}
        geometry = None
        if face is not None:
            f = obj.faces[face]
            pts_o = op.inverse().apply(np.array([p for p, _, fr in cts if fr > 0] or
                                                [p for p, _, _ in cts]))
            pts2 = f.to_2d(pts_o)
            hull = MultiPoint([tuple(p) for p in pts2]).convex_hull
            mf = measure_finger(obj, face, side, theta, oh, hand)
            n_face = op.R @ f.normal  # world; flat on the pad when it is minus the pad normal
            tilt = float(np.degrees(np.arccos(np.clip(float(n_face @ -pad_n), -1.0, 1.0))))
            rec.update({
                "d": _r(mf.d), "z": _r(mf.z), "tilt_deg": _r(tilt, 3),
                "points": [[_r(x), _r(y)] for x, y in pts2],
                "points_hull_area": _r(hull.area, 9),
                "footprint": _poly_coords(mf.footprint),
                "area": _r(mf.footprint.area, 9),
            })
            geometry = (mf.footprint, hull)
        fingers[side] = MeasuredFinger.model_validate(rec)
        if geometry is not None:
            fingers[side]._footprint, fingers[side]._hull = geometry
    return MeasuredState.model_validate({
        "fingers": fingers,
        "object_in_hand": {"position": [_r(x) for x in oh.t],
                           "R": [[_r(x) for x in row] for row in oh.R]},
        "object": obj.name, "object_digest": object_digest(obj.spec)})


def _region_iou(a: Polygon, b: Polygon) -> float:
    if a.is_empty or b.is_empty:
        return 0.0
    u = a.union(b).area
    return float(a.intersection(b).area / u) if u > 0 else 0.0


def goal_overlap(obj: ObjectModel, goals: list[str], face: str | None, region: Any) -> float:
    """The paper's metric: area(contact & goal) / area(contact), best goal region on that face."""
    if face is None or region is None or region.is_empty:
        return 0.0
    best = 0.0
    for g in goals:
        reg = obj.regions[g]
        if reg.face != face:
            continue
        if region.area > 0:
            best = max(best, float(region.intersection(reg.polygon).area / region.area))
        else:  # a line or a point: fraction of it inside
            inside = region.intersection(reg.polygon)
            denom = region.length if region.length > 0 else 1.0
            frac = inside.length / denom if region.length > 0 else float(
                reg.polygon.covers(Point(region.coords[0])) if not region.is_empty else 0)
            best = max(best, float(frac))
    return best


def model_align(step: StepCommand | None) -> str:
    """The pad the model has the object lying flat on after `step` (docs/model.md §3), read from
    the step's command: a step that slides (`slide` in its command) keeps it flat on the
    high-friction pad, a rotation (`rotation`) on the position-controlled pad (the other
    finger touches a vertex); otherwise the left pad (the closed chain tried first)."""
    if step is None:
        return "left"
    if step.slide is not None:
        return "left" if step.pads.left == "high" else "right"
    if step.rotation is not None:
        return "left" if step.control.left == "position" else "right"
    return "left"


def _finger_comparison(obj: ObjectModel, predicted: Snapshot, m: MeasuredFinger, side: str,
                       goals: list[str]) -> dict[str, Any]:
    """One finger's predicted contact against its measurement."""
    pc = predicted.contact.side(side)
    ppoly = Polygon(pc.polygon) if len(pc.polygon) >= 3 else Polygon()
    st = predicted.state
    rec: dict[str, Any] = {"predicted_face": pc.face, "measured_face": m.face}
    match = m.face == pc.face
    rec["face_match"] = match
    if match:
        foot, hull = m.footprint_region, m.points_region
        cen_err = (float(np.hypot(*(np.array(foot.centroid.coords[0]) -
                                    np.array(ppoly.centroid.coords[0]))))
                   if not foot.is_empty and not ppoly.is_empty else None)
        rec["centroid_error_mm"] = None if cen_err is None else _r(cen_err * 1e3, 3)
        rec["iou"] = _r(_region_iou(foot, ppoly), 4)
        rec["iou_points"] = _r(_region_iou(hull, ppoly)
                               if isinstance(hull, Polygon) else 0.0, 4)
        rec["d_error_mm"] = _r((m.d - getattr(st, f"d_{side}")) * 1e3, 3)
        rec["z_error_mm"] = _r((m.z - st.z) * 1e3, 3) if side == "left" else None
    else:
        rec.update({"centroid_error_mm": None, "iou": 0.0, "iou_points": 0.0,
                    "d_error_mm": None, "z_error_mm": None})
    rec["overlap"] = _r(goal_overlap(obj, goals, m.face, m.footprint_region), 4)
    predicted_overlap = predicted.overlap.side(side) if predicted.overlap is not None else 0.0
    rec["predicted_overlap"] = _r(predicted_overlap, 4)
    return rec


def compare(obj: ObjectModel, hand: Any, predicted: Snapshot, measured: MeasuredState,
            goals: list[str], align: str = "left") -> dict[str, Any]:
    """Predicted snapshot vs measured state: per finger and the step's worst case (the
    fields of a trial result's `Comparison`). The predicted orientation is the model's own:
    the object flat on the `align` pad."""
    pred_oh = object_in_hand(obj, predicted, hand, align=align)
    R_meas = np.array(measured.object_in_hand.R)
    rot_err = rotation_angle_deg(pred_oh.R, R_meas)
    per = {side: _finger_comparison(obj, predicted, measured.fingers.side(side), side, goals)
           for side in SIDES}
    cen = [per[s]["centroid_error_mm"] for s in SIDES]
    return {
        "face_match": all(per[s]["face_match"] for s in SIDES),
        "centroid_error_mm": None if any(c is None for c in cen) else max(cen),
        "rotation_error_deg": _r(rot_err, 3),
        "iou": min(per[s]["iou"] for s in SIDES),
        "fingers": per,
    }
