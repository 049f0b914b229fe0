"""The finger path of an in-hand rotation: the object rolls about one corner on each pad.

How the real hand rotates (MODEL.md §3): both pads high, one finger position-controlled, the
other torque-controlled keeping contact. With both contacts sticking, the object, the two
fingers and the palm form a four-bar linkage whose coupler is the object between its two
pivot corners: the corner at the end of the position pad's face toward the new face (cw: the
proximal end of the left face; ccw: the distal end of the left face) and the opposite corner
on the torque pad. The position finger is driven along that linkage's path until the object
has turned by the exterior angle relative to it; the torque finger follows.

Everything here is computed from the grasp as the sim has it when the rotation starts (the
pivots' places on the pads, including how far a corner has sunk into a compliant pad): the
path is a controller's plan, not a reset of the object.

Statics (reported, not hidden): a two-force coupler needs the line between the pivots inside
both friction cones. From flat contact it makes the angle atan(l / w) with the pad normal
(l: face length along the finger, w: width between the faces), so rolling can start only if
mu >= l / w; for a 3 x 2 cm face at mu = 1 the object slides along the position pad instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from vftwin.twin.description import HandDims
from vftwin.twin.grasp_frames import Pose, finger_dir, joint_origin, pad_normal

TOUCH_TOL = 0.004  # m: a hull vertex this close to the deepest one on a pad touches it


def _rot2(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def cross_section(obj_vertices: np.ndarray, obj_in_hand: Pose) -> np.ndarray:
    """The object's outline in the finger plane (hand x-y), counter-clockwise (a prism along
    the hand normal, as every rotation in the model is)."""
    pts = obj_in_hand.apply(obj_vertices)[:, :2]
    hull = ConvexHull(pts)
    return pts[hull.vertices]


def _pad_coords(side: str, theta: float, hand: HandDims, pts: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """(along the finger, height above the pad surface) of 2-D points."""
    j = joint_origin(side, hand)[:2]
    e, p = finger_dir(theta)[:2], pad_normal(side, theta)[:2]
    rel = pts - j
    return rel @ e, rel @ p - hand.finger_width


@dataclass(frozen=True)
class RollPath:
    position: str  # the position-controlled side
    torque: str
    psi_end: float  # rad: object rotation relative to the position finger at the end
    psi: np.ndarray  # samples of that rotation (rad, >= 0)
    theta_position: np.ndarray  # position finger angle along the path
    theta_torque: np.ndarray  # torque finger angle along the path (for reference)
    lever_position: float  # m: pivot distance along the position finger
    lever_torque: float  # m: pivot distance along the torque finger
    cone_angle_deg: float  # angle between the pivot line and the position pad normal at start

    def theta_at(self, psi: float) -> float:
        return float(np.interp(psi, self.psi, self.theta_position))


def roll_path(hand: HandDims, section: np.ndarray, theta: dict[str, float], ccw: bool,
              new_normal: np.ndarray, n: int = 61, overshoot: float = 0.0) -> RollPath | None:
    """The four-bar path of a rotation, from the current grasp, until the face whose outward
    normal is `new_normal` (hand plane, now) lies flat on the position pad.

    `section`: the object's outline in the hand plane now; `theta`: the finger angles now.
    Returns None when the linkage has no solution (the corners cannot stay on the pads).
    """
    pos, tq = ("right", "left") if ccw else ("left", "right")
    # the pivot on each pad: the touching outline vertex at the required end of the face
    def pivot(side: str, distal_end: bool) -> tuple[np.ndarray, float, float]:
        along, height = _pad_coords(side, theta[side], hand, section)
        touching = np.flatnonzero(height <= height.min() + TOUCH_TOL)
        k = touching[np.argmax(along[touching])] if distal_end else \
            touching[np.argmin(along[touching])]
        return section[k], float(along[k]), float(height[k])

    # both directions: the position pivot is the proximal end of its face, the torque pivot
    # the distal end of its face (cw: left proximal + right distal; ccw: mirrored)
    p_pos, a, g_pos = pivot(pos, distal_end=False)
    p_tq, b, g_tq = pivot(tq, distal_end=True)
    sgn = 1.0 if ccw else -1.0  # object turn relative to the position finger
    # pivot-to-pivot vector in the position finger's frame (columns: pad normal, finger dir)
    def frame(side: str, th: float) -> np.ndarray:
        return np.column_stack([pad_normal(side, th)[:2], finger_dir(th)[:2]])

    F0 = frame(pos, theta[pos])
    delta = F0.T @ (p_tq - p_pos)
    normal_angle = math.degrees(math.atan2(abs(delta[1]), abs(delta[0])))
    j_pos, j_tq = joint_origin(pos, hand)[:2], joint_origin(tq, hand)[:2]
    fw_pos, fw_tq = hand.finger_width + g_pos, hand.finger_width + g_tq

    def resid(x: np.ndarray, psi: float) -> np.ndarray:
        tp, tt = float(x[0]), float(x[1])
        P = j_pos + a * finger_dir(tp)[:2] + fw_pos * pad_normal(pos, tp)[:2]
        Q = P + frame(pos, tp) @ (_rot2(sgn * psi) @ delta)
        rel = Q - j_tq
        return np.array([rel @ pad_normal(tq, tt)[:2] - fw_tq, rel @ finger_dir(tt)[:2] - b])

    # rotation (relative to the position finger) that turns new_normal onto -pad normal
    m = F0.T @ np.asarray(new_normal, dtype=float)[:2]
    alpha = sgn * (math.atan2(0.0, -1.0) - math.atan2(m[1], m[0]))
    alpha = (alpha + math.pi) % (2 * math.pi) - math.pi
    if alpha <= 0:
        return None
    psi_end = alpha + overshoot
    psis = np.linspace(0.0, psi_end, n)
    x = np.array([theta[pos], theta[tq]], dtype=float)
    # the start is on the path up to the pivots' own offsets: solve it first
    th_p, th_t = [], []
    for psi in psis:
        for _ in range(30):
            r = resid(x, float(psi))
            if np.abs(r).max() < 1e-11:
                break
            J = np.zeros((2, 2))
            for k in range(2):
                dx = np.zeros(2)
                dx[k] = 1e-7
                J[:, k] = (resid(x + dx, float(psi)) - r) / 1e-7
            try:
                x = x - np.linalg.solve(J, r)
            except np.linalg.LinAlgError:
                return None
        if np.abs(resid(x, float(psi))).max() > 1e-8:
            return None
        th_p.append(float(x[0]))
        th_t.append(float(x[1]))
    return RollPath(pos, tq, alpha, psis, np.array(th_p), np.array(th_t), a, b, normal_angle)
