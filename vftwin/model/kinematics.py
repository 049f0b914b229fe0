"""Closed-chain kinematics of the two-finger hand holding an object between parallel faces.

Hand frame: left joint at the origin, right joint at (w_p, 0); angles from +x. A pad's
surface lies `f_w` from its joint axis line, toward the object. The object touches the
fixed (high-friction) finger flat; the other finger touches the object's proximal corner on
its contacted face at distance `d` from its joint. Both cases have closed forms (the
authors used a numerical root finder from 31 starting guesses).
"""

from __future__ import annotations

import math
from functools import lru_cache

from vftwin.model.hand import Hand

FIXED_LEFT = "left"  # object fixed to the left pad, sliding on the right one
FIXED_RIGHT = "right"  # object fixed to the right pad, sliding on the left one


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
