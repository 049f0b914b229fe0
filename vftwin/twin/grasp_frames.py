"""Where the object sits in the hand frame: from a predicted snapshot, and back from the sim.

Hand frame as in `description`: left joint at the origin, right joint at (palm_width, 0, 0),
z = hand normal. A finger at angle theta points along e(theta) = (cos, sin, 0); its pad surface
lies `finger_width` from the joint axis line toward the object, along the pad normal
p_left = (sin, -cos, 0) for the left finger and p_right = (-sin, cos, 0) for the right.
The pad centre height is z_h = 0 (the pads span +-pad_height/2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pybullet as pb
from shapely.geometry import Polygon

from vftwin.errors import InputError
from vftwin.model.hand import Hand
from vftwin.model.objects import ObjectModel
from vftwin.schemas.plan import Snapshot

SIDES = ("left", "right")


def finger_dir(theta: float) -> np.ndarray:
    return np.array([np.cos(theta), np.sin(theta), 0.0])


def pad_normal(side: str, theta: float) -> np.ndarray:
    """Unit normal of the pad surface, pointing from the pad toward the object."""
    s, c = np.sin(theta), np.cos(theta)
    return np.array([s, -c, 0.0]) if side == "left" else np.array([-s, c, 0.0])


def joint_origin(side: str, hand: Hand) -> np.ndarray:
    return np.zeros(3) if side == "left" else np.array([hand.palm_width, 0.0, 0.0])


@dataclass(frozen=True)
class Pose:
    """Rigid transform: x_parent = R @ x_child + t."""

    R: np.ndarray
    t: np.ndarray

    def apply(self, pts: np.ndarray) -> np.ndarray:
        return np.asarray(pts, dtype=float) @ self.R.T + self.t

    def inverse(self) -> Pose:
        return Pose(self.R.T, -self.R.T @ self.t)

    def __mul__(self, other: Pose) -> Pose:
        return Pose(self.R @ other.R, self.R @ other.t + self.t)


def quat_from_matrix(m: np.ndarray) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a rotation matrix; plain floats (called every tick)."""
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = np.asarray(m, dtype=float).tolist()
    t = a00 + a11 + a22
    if t > 0:
        s = 0.5 / math.sqrt(t + 1.0)
        return ((a21 - a12) * s, (a02 - a20) * s, (a10 - a01) * s, 0.25 / s)
    if a00 >= a11 and a00 >= a22:
        s = 2.0 * math.sqrt(1.0 + a00 - a11 - a22)
        return (0.25 * s, (a10 + a01) / s, (a20 + a02) / s, (a21 - a12) / s)
    if a11 >= a22:
        s = 2.0 * math.sqrt(1.0 + a11 - a22 - a00)
        return ((a10 + a01) / s, 0.25 * s, (a21 + a12) / s, (a02 - a20) / s)
    s = 2.0 * math.sqrt(1.0 + a22 - a00 - a11)
    return ((a20 + a02) / s, (a21 + a12) / s, 0.25 * s, (a10 - a01) / s)


def matrix_from_quat(q: Any) -> np.ndarray:
    return np.array(pb.getMatrixFromQuaternion(q)).reshape(3, 3)


def rotation_axis(dR: np.ndarray) -> np.ndarray:
    """Unit axis of a rotation matrix, also at 180 degrees (where the skew part vanishes)."""
    axis = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]])
    n = float(np.linalg.norm(axis))
    if n > 1e-9:
        return axis / n
    w, v = np.linalg.eigh(0.5 * (dR + dR.T))
    return v[:, int(np.argmax(w))]


def snapshot_chain(obj: ObjectModel, snap: Snapshot, hand: Hand) -> str:
    """The pad a snapshot's finger angles hold the object flat on: the snapshot's `flat_on`
    (the planner's chain). A plan made before it was recorded (or a hand-made one without
    it): "right" when the angles are a closed chain fixed to the right pad and not one fixed
    to the left (a start whose left chain leaves the joint limits: the plan takes the left
    chain when it can), else "left". For `object_in_hand`'s `align`."""
    if snap.flat_on is not None:
        return snap.flat_on
    from vftwin.model.grasp import sliding_lengths
    from vftwin.model.kinematics import (
        CHAINS,
        FIXED_LEFT,
        FIXED_RIGHT,
        closed_chain_angles,
        proximal_offset,
    )

    st, fa = snap.state, snap.finger_angles
    if fa is None or st.width is None:
        return "left"
    th = (fa.left, fa.right)
    lengths = sliding_lengths(obj, st.left_face, st.right_face, st.distal)
    offset = proximal_offset(obj, st.left_face, st.right_face, st.distal)

    def holds(fixed: str) -> bool:
        for chain in CHAINS:
            got = closed_chain_angles(hand, st.d_left, st.d_right, st.width, fixed, chain,
                                      lengths, offset)
            if got is not None and max(abs(got[0] - th[0]), abs(got[1] - th[1])) < 1e-5:
                return True
        return False

    return "right" if not holds(FIXED_LEFT) and holds(FIXED_RIGHT) else "left"


def object_in_hand(obj: ObjectModel, snap: Snapshot, hand: Hand,
                   align: str = "left") -> Pose:
    """Predicted object pose in the hand frame (object -> hand) of a plan snapshot.

    The model fixes the faces, the distal direction and d/z but not the object's small in-plane
    tilt between two non-parallel pads: `align` puts the object flat on the left pad, on the
    right pad, or ("mean") halfway between the two finger angles.
    """
    st = snap.state
    if snap.finger_angles is None:
        raise InputError("a snapshot without finger angles does not place the object in the hand")
    th = snap.finger_angles.by_side()
    theta = {"left": th["left"], "right": th["right"],
             "mean": 0.5 * (th["left"] + th["right"])}[align]
    lf = obj.faces[st.left_face]
    a = np.asarray(st.distal, dtype=float)
    n = lf.normal
    hn = np.cross(a, n)
    src = np.column_stack([a, n, hn])
    e = finger_dir(theta)
    dst = np.column_stack([e, -pad_normal("left", theta), [0.0, 0.0, 1.0]])
    R = dst @ src.T
    s_min = float((lf.vertices @ a).min())
    c_l = lf.centroid
    th_l = th["left"]
    e_l = finger_dir(th_l)
    target = (st.d_left + float(c_l @ a) - s_min) * e_l \
        + hand.finger_width * pad_normal("left", th_l) - st.z * np.array([0, 0, 1.0])
    return Pose(R, target - R @ c_l)


@dataclass(frozen=True)
class MeasuredFinger:
    d: float  # joint to the contacted face's proximal edge, along the finger
    z: float  # pad centre height above the contacted face's centroid, along n_h
    footprint: Polygon  # pad rectangle projected on the face, clipped to it (face frame)


def pad_corners_hand(side: str, theta: float, hand: Hand) -> np.ndarray:
    j = joint_origin(side, hand)
    e, p = finger_dir(theta), pad_normal(side, theta)
    h2 = hand.pad_height / 2
    base = j + hand.finger_width * p
    return np.array([
        base + s * e + np.array([0, 0, zz])
        for s, zz in ((0.0, -h2), (hand.finger_length, -h2), (hand.finger_length, h2), (0.0, h2))
    ])


def measure_finger(obj: ObjectModel, face_id: str, side: str, theta: float,
                   obj_in_hand: Pose, hand: Hand, distal_hand: np.ndarray | None = None
                   ) -> MeasuredFinger:
    """d, z and the pad footprint of one finger on `face_id`, from the object pose in the hand."""
    face = obj.faces[face_id]
    verts_h = obj_in_hand.apply(face.vertices)
    e = finger_dir(theta)
    j = joint_origin(side, hand)
    d = float(((verts_h - j) @ e).min())
    z = float(-(obj_in_hand.apply(face.centroid[None, :])[0][2]))
    corners_o = obj_in_hand.inverse().apply(pad_corners_hand(side, theta, hand))
    rect = Polygon(face.to_2d(corners_o))
    if not rect.is_valid or rect.area <= 0:
        rect = rect.convex_hull
    foot = rect.intersection(face.polygon)
    if not isinstance(foot, Polygon):
        foot = Polygon()
    return MeasuredFinger(d, z, foot)


def rotation_angle_deg(Ra: np.ndarray, Rb: np.ndarray) -> float:
    c = (np.trace(Ra.T @ Rb) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def rot_about(axis: np.ndarray, angle: float) -> np.ndarray:
    from vftwin.model.geometry import rotation_about

    return rotation_about(np.asarray(axis, dtype=float), angle)
