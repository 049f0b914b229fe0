"""The planner's side of an in-hand rotation rolling about one corner on each pad.

Both pads high, the object rolls without slip about the corner at the end of the position
pad's face toward the new face and the opposite corner on the torque pad
(GraspSpace.roll_pivots; the twin's controller, vftwin/twin/rolling.py, drives the same
four-bar linkage): the object between the two corners is the coupler, the fingers the cranks.
Here, from a model state and its finger angles, the finger angles along the whole roll (for
joint limits along the path) and the friction the roll needs.

Statics: the object is a two-force member between the corners, so each pad's force lies along
the line between them. At the start that line makes the angle atan(s / w) with the pad
normal (s: the corners' separation along the finger, w: across), so rolling needs
mu >= s / w on both pads (mu: the pad's high friction times the object's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vftwin.model.grasp import LEFT, RIGHT, GraspSpace, GraspState
from vftwin.model.kinematics import CHAINS, FIXED_LEFT

TWO_PI = 2.0 * math.pi


def _e(t: float) -> np.ndarray:
    return np.array([math.cos(t), math.sin(t)])


def pad_normal(side: str, t: float) -> np.ndarray:
    """A pad's normal toward the object (hand frame, docs/model.md)."""
    return np.array([math.sin(t), -math.cos(t)]) if side == LEFT else np.array(
        [-math.sin(t), math.cos(t)])


def _rot(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def roll_slope(space: GraspSpace, gid: int, ccw: bool) -> float:
    """s / w of the line between the two pivot corners (see the module's text)."""
    g = space.grasps[gid]
    vl, vr = space.roll_pivots(gid, ccw)
    return abs(float((vr - vl) @ g.distal)) / max(g.width, 1e-12)


@dataclass(frozen=True)
class RollAngles:
    psi: np.ndarray  # rad: the object's turn relative to the position finger
    theta_left: np.ndarray
    theta_right: np.ndarray


def flat_on_left(space: GraspSpace, s: GraspState, theta: tuple[float, float]) -> bool:
    """Whether the finger angles `theta` at `s` hold the object flat on the left pad: they are
    the angles of a chain fixed to the left pad (either closed-chain rule's)."""
    return any(space.angles(s.grasp, s.d_left, s.d_right, FIXED_LEFT, chain) == theta
               for chain in CHAINS)


def placed(space: GraspSpace, s: GraspState, theta: tuple[float, float], point: np.ndarray
           ) -> np.ndarray:
    """An object point (object frame) in the hand plane at state `s` and these angles: the
    object flat on the pad whose closed chain gives them (the left one if both do)."""
    hand, g = space.hand, space.grasps[s.grasp]
    fixed_left = flat_on_left(space, s, theta)
    side = LEFT if fixed_left else RIGHT
    face = space.obj.faces[g.face(side)]
    along = float(point @ g.distal) - space.proximal_edge(s.grasp, side)
    across = -float((point - face.centroid) @ face.normal)
    t = theta[0] if side == LEFT else theta[1]
    j = np.zeros(2) if side == LEFT else np.array([hand.palm_width, 0.0])
    return j + (s.d(side) + along) * _e(t) + (hand.finger_width + across) * pad_normal(side, t)


def roll_angles(space: GraspSpace, s: GraspState, ccw: bool, theta: tuple[float, float],
                n: int = 24) -> RollAngles | None:
    """Both finger angles along the roll from `s` (finger angles `theta`) until the new face
    lies flat on the position pad; None where the linkage has no solution on the way."""
    r = space.rotation(s.grasp, ccw)
    if r is None:
        return None
    hand = space.hand
    pos, tq = (RIGHT, LEFT) if ccw else (LEFT, RIGHT)
    joints = {LEFT: np.zeros(2), RIGHT: np.array([hand.palm_width, 0.0])}
    th = {LEFT: theta[0], RIGHT: theta[1]}
    piv = dict(zip((LEFT, RIGHT), space.roll_pivots(s.grasp, ccw), strict=True))
    P0, Q0 = placed(space, s, theta, piv[pos]), placed(space, s, theta, piv[tq])
    jp, jt = joints[pos], joints[tq]
    rho = float(np.hypot(*(Q0 - jt)))
    fw = hand.finger_width
    if rho <= fw:
        return None
    b = math.sqrt(rho * rho - fw * fw)
    sgn = 1.0 if ccw else -1.0
    fixed_left = flat_on_left(space, s, theta)
    eps = 0.0 if (fixed_left == (pos == LEFT)) else th[LEFT if fixed_left else RIGHT] - th[pos]
    psi_end = r.angle - sgn * eps
    if psi_end <= 0:
        return None
    delta, vp0, dj = Q0 - P0, P0 - jp, jp - jt
    ang_dj, ndj = math.atan2(dj[1], dj[0]), float(np.hypot(*dj))
    psis = np.linspace(0.0, psi_end, n + 1)
    # the coupler's position-pivot-to-torque-pivot vector turned by each psi, all at once
    cs, sn = np.cos(sgn * psis), np.sin(sgn * psis)
    wx = vp0[0] + cs * delta[0] - sn * delta[1]
    wy = vp0[1] + sn * delta[0] + cs * delta[1]
    nw = np.hypot(wx, wy)
    c = (rho * rho - ndj * ndj - nw * nw) / (2.0 * ndj * nw)
    if np.any(np.abs(c) > 1.0):
        return None
    base = ang_dj - np.arctan2(wy, wx)
    ac = np.arccos(c)
    dth = _branch(base + ac, base - ac)
    cd, sd = np.cos(dth), np.sin(dth)
    qx = dj[0] + cd * wx - sd * wy  # the torque pivot, from the torque joint
    qy = dj[1] + sd * wx + cd * wy
    beta = np.arctan2(qy, qx)
    off = math.atan2(fw, b)
    tp = th[pos] + dth
    tt = beta - off if tq == RIGHT else beta + off
    tl, tr = (tp, tt) if pos == LEFT else (tt, tp)
    return RollAngles(psis, np.asarray(tl, dtype=float), np.asarray(tr, dtype=float))


def _wrap(x: np.ndarray) -> np.ndarray:
    """x - 2 pi round(x / 2 pi): math.remainder(x, 2 pi), elementwise."""
    return x - TWO_PI * np.round(x / TWO_PI)


def _branch(c1: np.ndarray, c2: np.ndarray) -> np.ndarray:
    """The position finger's turn along the roll: at every sample the one of the linkage's
    two solutions nearest the previous sample's (the first: nearest 0; c1 on a tie),
    unwrapped. Vectorised for the usual case, a path that keeps to one branch; a path that
    switches is followed sample by sample."""
    first_c1 = abs(math.remainder(float(c1[0]), TWO_PI)) <= abs(
        math.remainder(float(c2[0]), TWO_PI))
    a, other = (c1, c2) if first_c1 else (c2, c1)
    u = np.empty_like(a)
    u[0] = _wrap(a[:1])[0]
    u[1:] = u[0] + np.cumsum(_wrap(np.diff(a)))
    near_a = np.abs(_wrap(a[1:] - u[:-1]))
    near_o = np.abs(_wrap(other[1:] - u[:-1]))
    if np.all(near_a <= near_o) if first_c1 else np.all(near_a < near_o):
        return u
    out, prev = np.empty_like(c1), 0.0
    for i in range(len(c1)):
        x1, x2 = float(c1[i]), float(c2[i])
        pick = x1 if abs(math.remainder(x1 - prev, TWO_PI)) <= abs(
            math.remainder(x2 - prev, TWO_PI)) else x2
        prev = out[i] = prev + math.remainder(pick - prev, TWO_PI)
    return out
