"""The roll path on the outline the twin simulates (vftwin/twin/rolling.py), not the planner's.

The curved prism's long edges are rounded (radius 4 mm) in the twin's collision shape: such a
corner rolls on the pad rather than pivoting. Pinned here, from the geometry alone:
  * along the whole path both pads touch the outline without cutting into it, and the
    object's point in contact with each pad does not slide on it (rolling, both pads high);
  * at the path's end the new face lies flat on the position pad (both its ends on the pad);
  * the statics' line (friction cones) joins the points where the pads bear, 2 r in from the
    box's corners, not the roundings' centres;
  * near an object's end the outline is sliced where the pads bear on it, not in the hand
    plane (which there grazes the end face and gives a sliver);
  * on a face tilted a degree or two, the first piece of the rounding past its low end is not
    taken for the face.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from tests.twin.handplans import HAND, load_spec, snapshot
from vftwin.model.hand import Hand
from vftwin.model.objects import object_from_spec
from vftwin.schemas.plan import Snapshot
from vftwin.twin.grasp_frames import Pose, finger_dir, joint_origin, object_in_hand, pad_normal
from vftwin.twin.rolling import _pivot, contact_height, cross_section, roll_path
from vftwin.twin.shapes import object_shape

H = Hand.from_spec(HAND)
CURVED = "rectangular_prism_curved"
# grasp before a rotate_cw (left face, right face, distal, d_left, d_right), new left face
GRASPS = [(("4", "2", (0, 1, 0), 0.11, 0.09), "1"), (("1", "3", (-1, 0, 0), 0.095, 0.07), "2")]


def _grasp(grasp: tuple, z: float = 0.0):
    lf, rf, distal, dl, dr = grasp
    obj = object_from_spec(load_spec(CURVED))
    st = {"left_face": lf, "right_face": rf, "distal": [float(x) for x in distal],
          "d_left": dl, "d_right": dr, "z": z}
    snap = snapshot(obj, st, [])
    oh = object_in_hand(obj, Snapshot.model_validate(snap), H, align="left")
    return obj, oh, snap["finger_angles"]


def _heights(side: str, theta: float, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    j = joint_origin(side, H)[:2]
    rel = pts - j
    return rel @ finger_dir(theta)[:2], rel @ pad_normal(side, theta)[:2] - H.finger_width


def _path(grasp: tuple, new_face: str):
    obj, oh, theta = _grasp(grasp)
    verts = object_shape(obj).true_vertices
    sec = cross_section(verts, oh, contact_height(verts, oh, H.pad_height))
    path = roll_path(H, sec, theta, False, oh.R @ obj.faces[new_face].normal)
    return obj, oh, sec, path


@pytest.mark.parametrize("grasp,new_face", GRASPS)
def test_rounded_corners_roll_on_both_pads_without_slipping(grasp, new_face) -> None:
    _, oh, sec, path = _path(grasp, new_face)
    assert path is not None
    theta0 = {path.position: path.theta_position[0], path.torque: path.theta_torque[0]}
    # a corner sunk into the pad at the start (the plan's angles for the box) stays sunk
    sunk = {side: _pivot(H, sec, side, theta0[side], side == path.torque).gap  # type: ignore
            for side in theta0}
    assert path.radius_position == pytest.approx(0.004, abs=2e-4)
    assert path.radius_torque == pytest.approx(0.004, abs=2e-4)
    dpsi = 1e-3
    worst_gap, worst_slip = 0.0, 0.0
    # the torque finger's path is the linkage's, for reference: at the ends its pad meets the
    # outline's next corner (it is torque-controlled and yields there); checked in between
    inner = (path.psi > 0.05 * path.psi_end) & (path.psi < 0.9 * path.psi_end)
    for k, psi in enumerate(path.psi[:-1]):
        R, t = path.placement(float(psi))
        R2, t2 = path.placement(float(psi) + dpsi)
        now, nxt = sec @ R.T + t, sec @ R2.T + t2
        for side, th, th2 in ((path.position, path.theta_position[k],
                               path.theta_at(float(psi) + dpsi)),
                              (path.torque, path.theta_torque[k],
                               float(np.interp(psi + dpsi, path.psi, path.theta_torque)))):
            if side == path.torque and not inner[k]:
                continue
            along, h = _heights(side, th, now)
            i = int(np.argmin(h))
            worst_gap = max(worst_gap, abs(float(h[i]) - sunk[side]))
            along2, _ = _heights(side, th2, nxt)
            # the material point in contact, relative to the pad: m of slip per rad of roll
            worst_slip = max(worst_slip, abs(float(along2[i] - along[i])) / dpsi)
    assert worst_gap < 2e-4  # m: touching, not cutting in or lifting off
    # a polygon of 15-degree pieces rolls with r sin(7.5 deg) ~ 0.5 mm/rad at most; taken
    # for a sharp corner (or rolled the wrong way) the contact slides r to 2r per rad (4-8 mm)
    assert worst_slip < 1.5e-3


@pytest.mark.parametrize("grasp,new_face", GRASPS)
def test_the_new_face_ends_flat_on_the_position_pad(grasp, new_face) -> None:
    obj, oh, _, path = _path(grasp, new_face)
    R, t = path.placement(path.psi_end)
    face = obj.faces[new_face]
    ends = oh.apply(face.vertices - obj.centroid)[:, :2] @ R.T + t
    th = path.theta_at(path.psi_end)
    _, h = _heights(path.position, th, ends)
    # the face's vertices are the bounding box's corners: 4 mm (r) outside the rounded
    # outline along each neighbouring face, so on the pad plane both ends lie on it
    assert np.abs(h).max() < 3e-4


@pytest.mark.parametrize("grasp,new_face,along,across", [(GRASPS[0][0], GRASPS[0][1], 0.02, 0.03),
                                                         (GRASPS[1][0], GRASPS[1][1], 0.03, 0.02)])
def test_the_statics_line_joins_the_tangent_points(grasp, new_face, along, across) -> None:
    # the pads bear where the flat faces end: 2 r in from the box's corners along the face
    path = _path(grasp, new_face)[3]
    assert path.cone_angle_deg == pytest.approx(
        math.degrees(math.atan((along - 2 * 0.004) / across)), abs=0.2)


def test_near_the_objects_end_the_outline_is_sliced_where_the_pads_bear() -> None:
    obj, oh, _ = _grasp(GRASPS[0][0], z=0.04)  # the pad centre at the end face
    c, s = math.cos(math.radians(1.0)), math.sin(math.radians(1.0))
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])  # 1 deg about hand x
    verts = object_shape(obj).true_vertices
    oh = Pose(tilt @ oh.R, tilt @ oh.t)
    # the end face's highest corner 0.1 mm past the hand plane (the twin's grasps at z = H/2)
    oh = Pose(oh.R, oh.t - np.array([0.0, 0.0, oh.apply(verts)[:, 2].max() - 1e-4]))
    at = contact_height(verts, oh, H.pad_height)
    z = oh.apply(verts)[:, 2]
    assert z.max() - H.pad_height / 2 < at < z.max()
    r = 0.004
    true_area = 0.03 * 0.02 - (4 - math.pi) * r * r
    assert ConvexHull(cross_section(verts, oh, at)).volume == pytest.approx(true_area, rel=0.01)
    # the hand plane cuts the tilted end face: a sliver (the twin's rotations saw 3 points)
    assert ConvexHull(cross_section(verts, oh, 0.0)).volume < 0.5 * true_area


def test_a_slightly_tilted_face_is_not_taken_for_its_rounding() -> None:
    obj, oh, theta = _grasp(GRASPS[1][0])
    c, s = math.cos(math.radians(2.0)), math.sin(math.radians(2.0))
    tilt = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    verts = object_shape(obj).true_vertices
    for R in (tilt, tilt.T):
        turned = Pose(R @ oh.R, R @ oh.t)
        sec = cross_section(verts, turned, contact_height(verts, turned, H.pad_height))
        for side, distal in (("left", False), ("right", True)):
            p = _pivot(H, sec, side, theta[side], distal_end=distal)
            assert p is not None
            assert p.radius == pytest.approx(0.004, abs=2e-4)
