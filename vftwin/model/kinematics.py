"""Closed-chain kinematics of the two-finger hand holding an object between parallel faces.

Hand frame: left joint at the origin, right joint at (w_p, 0); angles from +x. A pad's
surface lies `f_w` from its joint axis line, toward the object. The object touches the
fixed (high-friction) finger flat; the other finger touches the object's proximal corner on
its contacted face at distance `d` from its joint. Both cases have closed forms (the
authors used a numerical root finder from 31 starting guesses).

That is the paper's chain (`reference`). When the fingers are not parallel, the pad is
tilted against the face and only one end of their overlap touches: the proximal corner
when the fingers open toward their tips, else the far end, the face's distal corner or the
pad's tip, which the reference chain leaves up to 3 mm inside the pad. `touching_angles` (the
`touching` closed-chain rule) closes the chain through the end that really touches: the same
closed form through the point `k` beyond the face's proximal edge, which lies `d + k` along the
pad (to within `k (1 - cos tilt)`, 0.03 mm for 25 mm at 3 deg).

**General convex prisms** (issue 28). `d_left` and `d_right` count from each contacted face's
own proximal edge. On the paper's objects (boxes, regular hexagons: centrally symmetric
sections) the two edges lie at the same place along the distal direction; on a general prism
(a truncated triangle, an irregular hexagon) the right face's proximal edge lies `offset` =
`proximal_offset(...)` beyond the left face's (negative: before it). The object flat on the
left pad puts the right face's corner `d_left + offset` along the left finger; flat on the
right pad, the left face's corner lies `d_right - offset` along the right finger. Every
chain here takes that `offset` (0: the symmetric case, exactly the chains before).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from vftwin.model.hand import Hand
from vftwin.model.objects import ObjectModel

FIXED_LEFT = "left"  # object fixed to the left pad, sliding on the right one
FIXED_RIGHT = "right"  # object fixed to the right pad, sliding on the left one
CHAINS = ("reference", "touching")  # the closed-chain rules (a model's `closed_chain`)
OFFSET_TOL = 1e-5  # m: proximal edges this close along distal line up (the catalog rounds
# vertices to 1e-6 m: the paper's hexagons keep the symmetric chain, and their plans)


def _in_limits(hand: Hand, t1: float, t2: float) -> bool:
    return (
        0.0 < t1 < math.pi
        and 0.0 < t2 < math.pi
        and t1 <= hand.theta_left_max + 1e-9
        and t2 >= hand.theta_right_min - 1e-9
    )


@lru_cache(maxsize=200_000)
def finger_angles(
    hand: Hand, d_left: float, d_right: float, width: float, fixed: str
) -> tuple[float, float] | None:
    """(theta_left, theta_right) within the joint limits, or None if there is none."""
    fw, wp = hand.finger_width, hand.palm_width
    sols: list[tuple[float, float]] = []
    if fixed == FIXED_LEFT:
        r1 = math.hypot(fw + width, d_left)
        p1 = math.atan2(fw + width, d_left)
        c = (r1 * r1 + wp * wp - fw * fw - d_right * d_right) / (2.0 * wp * r1)
        if abs(c) > 1.0:
            return None
        for sgn in (1.0, -1.0):
            t1 = p1 + sgn * math.acos(c)
            ax = r1 * math.cos(t1 - p1) - wp
            ay = r1 * math.sin(t1 - p1)
            t2 = math.atan2(ay, ax) - math.atan2(fw, d_right)
            sols.append((t1, t2))
    else:
        r = math.hypot(fw + width, d_right)
        p = math.atan2(fw + width, d_right)
        c = (fw * fw + d_left * d_left - wp * wp - r * r) / (2.0 * wp * r)
        if abs(c) > 1.0:
            return None
        for sgn in (1.0, -1.0):
            t2 = -p + sgn * math.acos(c)
            px = wp + r * math.cos(t2 + p)
            py = r * math.sin(t2 + p)
            t1 = math.atan2(py, px) + math.atan2(fw, d_left)
            sols.append((t1, t2))
    good = [(_wrap(a), _wrap(b)) for a, b in sols]
    good = [s for s in good if _in_limits(hand, *s)]
    if not good:
        return None
    # Two roots: the object above the palm between the fingers is the one whose fingers are
    # closest to parallel (the other closes the chain with crossed fingers).
    return min(good, key=lambda s: abs(s[0] - s[1]))


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def any_angles(
    hand: Hand, d_left: float, d_right: float, width: float
) -> tuple[float, float] | None:
    """Angles for a grasp held with both pads high: either closed chain will do."""
    return finger_angles(hand, d_left, d_right, width, FIXED_LEFT) or finger_angles(
        hand, d_left, d_right, width, FIXED_RIGHT
    )


TOUCH_TOL = 1e-7  # m: a gap this small counts as touching


def _gap(hand: Hand, d_left: float, d_right: float, width: float, fixed: str, k: float,
         th: tuple[float, float]) -> float:
    """How far (m, < 0: inside) the sliding pad's surface lies from the point of the object's
    sliding face `k` beyond its proximal edge, at finger angles `th`, the object flat on the
    `fixed` pad."""
    tl, tr = th
    fw, wp = hand.finger_width, hand.palm_width
    if fixed == FIXED_LEFT:
        a, c = d_left + k, fw + width
        px, py = a * math.cos(tl) + c * math.sin(tl), a * math.sin(tl) - c * math.cos(tl)
        return (px - wp) * -math.sin(tr) + py * math.cos(tr) - fw
    a, c = d_right + k, fw + width
    px = wp + a * math.cos(tr) - c * math.sin(tr)
    py = a * math.sin(tr) + c * math.cos(tr)
    return px * math.sin(tl) - py * math.cos(tl) - fw


@lru_cache(maxsize=200_000)
def touching_angles(
    hand: Hand, d_left: float, d_right: float, width: float, fixed: str, length: float
) -> tuple[float, float] | None:
    """(theta_left, theta_right) of the chain through the end of the sliding pad's overlap
    with its face (`length` along the finger) that really touches (the module's text); None
    when that chain leaves the joint limits."""
    ref = finger_angles(hand, d_left, d_right, width, fixed)
    d_slide = d_right if fixed == FIXED_LEFT else d_left
    far = min(length, hand.finger_length - d_slide)  # the overlap's far end beyond the edge
    if far <= TOUCH_TOL:
        return ref
    free = ref if ref is not None else finger_angles(
        unlimited(hand), d_left, d_right, width, fixed)
    if free is None or _gap(hand, d_left, d_right, width, fixed, far, free) >= -TOUCH_TOL:
        return ref  # the proximal corner touches (or no chain closes at all)
    return finger_angles(hand, d_left + far, d_right + far, width, fixed)


def chain_offsets(d_left: float, d_right: float, fixed: str, offset: float
                  ) -> tuple[float, float]:
    """(d_left, d_right) as the symmetric chain fixed to `fixed` reads them: the fixed pad's
    d moved to where the other face's proximal corner lies along that pad (module text)."""
    if offset == 0.0:
        return d_left, d_right
    if fixed == FIXED_LEFT:
        return round(d_left + offset, 12), d_right
    return d_left, round(d_right - offset, 12)


def closed_chain_angles(hand: Hand, d_left: float, d_right: float, width: float,
                        fixed: str | None, chain: str, lengths: dict[str, float],
                        offset: float = 0.0) -> tuple[float, float] | None:
    """The finger angles of a model's closed-chain rule (`reference` | `touching`); `fixed`
    None: either chain, the left first; `lengths`: the sliding face's length along the finger
    for each `fixed` (the touching rule's); `offset`: the right face's proximal edge beyond
    the left face's along distal (`proximal_offset`; 0 on centrally symmetric sections)."""
    if abs(offset) < OFFSET_TOL:
        offset = 0.0
    fixes = (FIXED_LEFT, FIXED_RIGHT) if fixed is None else (fixed,)
    for f in fixes:
        dl, dr = chain_offsets(d_left, d_right, f, offset)
        if chain == "touching":
            a = touching_angles(hand, dl, dr, width, f, lengths[f])
        else:
            a = finger_angles(hand, dl, dr, width, f)
        if a is not None:
            return a
    return None


def proximal_offset(obj: ObjectModel, left_face: str, right_face: str,
                    distal: np.ndarray | Sequence[float]) -> float:
    """How far (m) the right face's proximal edge lies beyond the left face's along `distal`
    (module text): 0 where the section is centrally symmetric."""
    u = np.asarray(distal, dtype=float)
    u = u / float(np.linalg.norm(u))
    off = obj.faces[right_face].extent(u)[0] - obj.faces[left_face].extent(u)[0]
    return 0.0 if abs(off) < OFFSET_TOL else float(off)


@lru_cache(maxsize=16)
def unlimited(hand: Hand) -> Hand:
    """The hand with its joint limits lifted (the angles a chain would need)."""
    return dataclasses.replace(hand, theta_left_max=math.pi, theta_right_min=0.0)
