"""The finger path of an in-hand rotation: the object rolls about one corner on each pad.

How the real hand rotates (docs/model.md §3): both pads high, one finger position-controlled, the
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
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull

from vftwin.model.hand import Hand
from vftwin.twin.grasp_frames import Pose, finger_dir, joint_origin, pad_normal

FACE_ANGLE = math.radians(25.0)  # an outline edge this close to a pad's direction is a face
# an outline vertex where the outline turns by less than this lies inside a face: a mesh
# object's slice crosses the triangles' edges inside its faces, and a scanned hull's faces are
# a few tenths of a degree from flat (issue 28: r009_scanned's 36.7 mm face sliced into 13.3
# and 23.4 mm edges, the roll pivoted on the edge between them and stalled 41 deg short)
OUTLINE_MIN_TURN = math.radians(1.0)
# outline edges shorter than this fraction of the face they follow belong to a rounded corner
ROUND_EDGE_FRACTION = 0.3


def _rot2(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def cross_section(obj_vertices: np.ndarray, obj_in_hand: Pose, height: float = 0.0
                  ) -> np.ndarray:
    """The object's outline in the finger plane (hand x-y) at `height` along the hand normal
    (the pads' mid-plane): the slice of the convex object there, counter-clockwise. A slice,
    not a projection: an object tilted a little about the finger keeps its true outline."""
    v = obj_in_hand.apply(obj_vertices)
    z = v[:, 2] - height
    pts = [v[i, :2] for i in np.flatnonzero(np.abs(z) < 1e-12)]
    for i in range(len(v)):
        for j in range(i + 1, len(v)):
            if z[i] * z[j] < 0:
                t = z[i] / (z[i] - z[j])
                pts.append(v[i, :2] + t * (v[j, :2] - v[i, :2]))
    if len(pts) < 3:  # the plane misses the object: fall back to the projection
        pts = list(v[:, :2])
    arr = np.array(pts)
    hull = ConvexHull(arr)
    return merge_collinear(arr[hull.vertices])


def merge_collinear(outline: np.ndarray, min_turn: float = OUTLINE_MIN_TURN) -> np.ndarray:
    """A convex outline (counter-clockwise) without the vertices at which it turns by less
    than `min_turn` (rad): the points of a face's line between its two corners. A rounded
    corner's pieces turn by far more (90 deg / ROUND_QUAD_SEGS) and stay."""
    pts = np.asarray(outline, dtype=float)
    changed = True
    while changed and len(pts) > 3:
        changed = False
        n = len(pts)
        for i in range(n):
            a, b = pts[i] - pts[i - 1], pts[(i + 1) % n] - pts[i]
            la, lb = float(np.hypot(*a)), float(np.hypot(*b))
            turn = math.atan2(abs(a[0] * b[1] - a[1] * b[0]), float(a @ b)) if la * lb > 0 \
                else 0.0
            if turn < min_turn:
                pts = np.delete(pts, i, axis=0)
                changed = True
                break
    return pts


def contact_height(obj_vertices: np.ndarray, obj_in_hand: Pose, pad_height: float) -> float:
    """The height along the hand normal at which to slice the object for its outline: the
    middle of the span the pads (centred on the hand plane, `pad_height` tall) and the object
    share. Near an end of the object (a grasp at z = H/2 has half the pad past the end) the
    hand plane misses the object or grazes its end face, and the slice there is a sliver
    (measured: 3-point outlines a few mm across, whose corners are no corners of the
    object's section)."""
    z = obj_in_hand.apply(obj_vertices)[:, 2]
    lo, hi = max(float(z.min()), -pad_height / 2), min(float(z.max()), pad_height / 2)
    if lo >= hi:  # no overlap: the object's own middle
        return 0.5 * float(z.min() + z.max())
    return 0.5 * (lo + hi)


def _pad_coords(side: str, theta: float, hand: Hand, pts: np.ndarray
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
    radius_position: float = 0.0  # m: rounding of the position pad's corner (0: sharp)
    radius_torque: float = 0.0
    # (position finger angle, psi) -> (R, t): where the linkage puts the object, x -> R x + t
    # from its outline at the start (hand plane)
    motion: Callable[[float, float], tuple[np.ndarray, np.ndarray]] | None = field(
        default=None, repr=False, compare=False)

    def theta_at(self, psi: float) -> float:
        return float(np.interp(psi, self.psi, self.theta_position))

    def placement(self, psi: float) -> tuple[np.ndarray, np.ndarray]:
        """The object's planar motion from the start to `psi` along the path: (R, t) with
        x_then = R @ x_start + t (hand plane, m)."""
        assert self.motion is not None
        return self.motion(self.theta_at(psi), psi)


def roll_path(hand: Hand, section: np.ndarray, theta: dict[str, float], ccw: bool,
              new_normal: np.ndarray, n: int = 61, overshoot: float = 0.0) -> RollPath | None:
    """The four-bar path of a rotation, from the current grasp, until the face whose outward
    normal is `new_normal` (hand plane, now) lies flat on the position pad.

    `section`: the object's outline in the hand plane now; `theta`: the finger angles now.
    Returns None when the linkage has no solution (the corners cannot stay on the pads).
    """
    pos, tq = ("right", "left") if ccw else ("left", "right")
    pp = _pivot(hand, section, pos, theta[pos], distal_end=False)
    pt = _pivot(hand, section, tq, theta[tq], distal_end=True)
    if pp is None or pt is None:
        return None
    a = pp.along
    # where the torque pad meets its pivot once it has closed on it
    j_t = joint_origin(tq, hand)[:2]
    rel = pt.centre - j_t
    r = float(np.hypot(*rel))
    fw_t = hand.finger_width + pt.gap + pt.radius
    if r <= fw_t:
        return None
    b = math.sqrt(r * r - fw_t * fw_t)
    sgn = 1.0 if ccw else -1.0  # object turn relative to the position finger
    # pivot-to-pivot vector in a right-handed frame fixed to the position finger (columns:
    # the finger's right-hand normal (sin, -cos), the finger direction)
    def frame(side: str, th: float) -> np.ndarray:
        return np.column_stack([pad_normal("left", th)[:2], finger_dir(th)[:2]])

    F0 = frame(pos, theta[pos])
    delta = F0.T @ (pt.centre - pp.centre)
    # statics: the line between the points where the pads bear (a rounding's tangent point,
    # not its centre: the two forces pass through the contacts)
    touch = F0.T @ (pt.point - pp.point)
    normal_angle = math.degrees(math.atan2(abs(touch[1]), abs(touch[0])))
    j_pos, j_tq = joint_origin(pos, hand)[:2], joint_origin(tq, hand)[:2]
    fw_pos = hand.finger_width + pp.gap + pp.radius
    # a rounded corner rolls: its centre moves r * phi along the pad (phi: the object's
    # ccw turn relative to that pad), by (z x n) . e = +1 on the left pad, -1 on the right
    roll_p = pp.radius * (1.0 if pos == "left" else -1.0)
    roll_t = pt.radius * (1.0 if tq == "left" else -1.0)
    th_p0, th_t0 = theta[pos], theta[tq]

    def centre(tp: float, psi: float) -> np.ndarray:  # the position pad's pivot
        return (j_pos + (a + roll_p * sgn * psi) * finger_dir(tp)[:2]
                + fw_pos * pad_normal(pos, tp)[:2])

    def motion(tp: float, psi: float) -> tuple[np.ndarray, np.ndarray]:
        R = frame(pos, tp) @ _rot2(sgn * psi) @ F0.T
        return R, centre(tp, psi) - R @ centre(th_p0, 0.0)

    def resid(x: np.ndarray, psi: float) -> np.ndarray:
        tp, tt = float(x[0]), float(x[1])
        P = centre(tp, psi)
        Q = P + frame(pos, tp) @ (_rot2(sgn * psi) @ delta)
        rel = Q - j_tq
        phi_t = (tp - th_p0) + sgn * psi - (tt - th_t0)
        return np.array([rel @ pad_normal(tq, tt)[:2] - fw_t,
                         rel @ finger_dir(tt)[:2] - b - roll_t * phi_t])

    # rotation (relative to the position finger) that turns new_normal onto -pad normal
    m = F0.T @ np.asarray(new_normal, dtype=float)[:2]
    # the face ends turned to the pad: along -pad normal, i.e. angle pi (left) or 0 (right)
    target = math.pi if pos == "left" else 0.0
    alpha = sgn * (target - math.atan2(m[1], m[0]))
    alpha = (alpha + math.pi) % (2 * math.pi) - math.pi
    if alpha <= 0:
        return None
    psi_end = alpha + overshoot
    psis = np.linspace(0.0, psi_end, n)
    x = np.array([theta[pos], theta[tq]], dtype=float)
    traced = _trace(resid, x, psis)
    if traced is None:
        return None
    return RollPath(pos, tq, alpha, psis, traced[0], traced[1], a, b, normal_angle,
                    pp.radius, pt.radius, motion)


@dataclass(frozen=True)
class Pivot:
    """Where a pad bears on the object's outline at the start of a roll."""

    centre: np.ndarray  # 2-D: the corner, or the centre of its rounding
    point: np.ndarray  # 2-D: where the pad bears: the corner, or the rounding's tangent point
    along: float  # m: the centre's coordinate along the finger
    gap: float  # m (<= 0): how far the corner has sunk into the pad
    radius: float  # m: the corner's rounding (0: a sharp corner)


def _corner_radius(section: np.ndarray, o: int, m: int, face_len: float
                   ) -> tuple[float, np.ndarray]:
    """The rounding at the end `m` of the face edge o -> m of a convex outline: the short
    edges past `m` (shorter than ROUND_EDGE_FRACTION of the face) are an arc, which meets the
    next long edge (the neighbouring face). Returns (radius, unit inward normal of the face);
    radius 0 for a sharp corner. From the tangent point T = section[m], the faces' lines meet
    at the virtual corner V, and a rounding of radius r with exterior angle beta has
    |V - T| = r tan(beta / 2)."""
    n = len(section)
    step = 1 if m == (o + 1) % n else -1
    u = m
    for _ in range(n - 2):
        nxt = (u + step) % n
        if float(np.hypot(*(section[nxt] - section[u]))) >= ROUND_EDGE_FRACTION * face_len:
            break
        u = nxt
    a_dir = section[m] - section[o]
    a_dir = a_dir / np.hypot(*a_dir)
    inward = np.array([-a_dir[1], a_dir[0]])
    if inward @ (section.mean(axis=0) - section[m]) < 0:
        inward = -inward
    if u == m:
        return 0.0, inward
    b_dir = section[(u + step) % n] - section[u]
    b_dir = b_dir / np.hypot(*b_dir)
    beta = math.atan2(abs(a_dir[0] * b_dir[1] - a_dir[1] * b_dir[0]), float(a_dir @ b_dir))
    # V = T + s a_dir = U + t b_dir (U = section[u])
    A = np.column_stack([a_dir, -b_dir])
    try:
        s_t = np.linalg.solve(A, section[u] - section[m])
    except np.linalg.LinAlgError:
        return 0.0, inward
    if beta < 1e-6 or s_t[0] <= 0:
        return 0.0, inward
    return float(s_t[0] / math.tan(beta / 2)), inward


def _pivot(hand: Hand, section: np.ndarray, side: str, theta: float, distal_end: bool
           ) -> Pivot | None:
    """The corner a pad pivots on, or None when no outline edge lies along the pad.

    The face each pad bears on is the outline edge nearly parallel to the pad (within
    FACE_ANGLE) with the smallest mean height above it, among the edges not shorter than
    ROUND_EDGE_FRACTION of the longest (on a face tilted by a degree or two, the first piece of
    the rounding past its low end lies lower than the face); the pivot is its proximal end on the
    position pad and its distal end on the torque pad (cw: left proximal + right distal
    corner; ccw: mirrored). A gap under the pivot (a pad touching the face's other end, as the
    plan's non-parallel finger angles give) closes as the torque finger follows. A rounded
    corner (the curved prism's) is described by its centre and radius: it rolls on the pad."""
    along, height = _pad_coords(side, theta, hand, section)
    n = len(section)
    lengths = np.hypot(*(np.roll(section, -1, axis=0) - section).T)
    best = None
    for i in range(n):
        k = (i + 1) % n
        da, dh = along[k] - along[i], height[k] - height[i]
        if abs(math.atan2(dh, da)) > FACE_ANGLE and abs(math.atan2(-dh, -da)) > FACE_ANGLE:
            continue
        if lengths[i] < ROUND_EDGE_FRACTION * lengths.max():  # a piece of a rounded corner
            continue
        mean_h = 0.5 * (height[i] + height[k])
        if best is None or mean_h < best[0]:
            best = (mean_h, i, k)
    if best is None:
        return None
    i, k = best[1], best[2]
    m = (i if along[i] > along[k] else k) if distal_end else (i if along[i] < along[k] else k)
    o = k if m == i else i
    radius, inward = _corner_radius(section, o, m, float(np.hypot(*(section[k] - section[i]))))
    centre = section[m] + radius * inward
    c_along, _ = _pad_coords(side, theta, hand, centre[None, :])
    return Pivot(centre, section[m], float(c_along[0]), min(float(height[m]), 0.0), radius)


def _trace(resid: Callable[[np.ndarray, float], np.ndarray], x: np.ndarray, psis: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray] | None:
    """Both finger angles along the path: Newton's method on `resid` at each psi, from the
    previous solution (the start is on the path up to the pivots' own offsets: solved first).
    None where it does not converge."""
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
    return np.array(th_p), np.array(th_t)
