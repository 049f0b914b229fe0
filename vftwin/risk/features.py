"""What the success model knows of one step: numbers computed from the planner's problem,
the primitive and the states before and after it, the same at fitting time (atlas samples,
tools/fit_success_model.py) and at planning time (the risk cost)."""

from __future__ import annotations

from typing import Any

from vftwin.model.grasp import SIDES, GraspState
from vftwin.planner.problem import Problem

FAMILIES = ("move", "pivot", "rotate", "slide")
# name -> unit, in the order of the model's coefficients
FEATURES: dict[str, str] = {
    "tip_margin_mm": "mm: the contact nearest a fingertip (finger length - d), before or after",
    "held_tip_margin_mm": "mm: the same of the finger that keeps its contact (its d unchanged: "
    "a slide's other finger, which holds the object), else of both",
    "skew_deg": "deg: the fingers' angle from parallel, the worse of before and after",
    "chain_gap_deg": "deg: the two closed chains' finger angles apart before the step "
    "(what a slide that switches chain must bridge)",
    "joint_margin_deg": "deg: the after state's finger angles inside the joint limits "
    "(the end of a roll)",
    "engagement": "the smaller pad contact area over the pad height squared, min over the "
    "fingers before and after (at most 1)",
    "width_mm": "mm: the grasp's width between the pads (the object's class by size)",
    "edge_radius_mm": "mm: the object's rounded edges' radius (its shape's round_edges; 0: "
    "sharp), what a pivot or a roll turns the object over",
}
# engagement's effect is not linear: campaign slides (seeds 4-7) failed 3 of 89 below 0.25,
# 16 of 3100 from 0.25 to 0.35 and 0 of 3563 above, so the model also has a step at each of
# these thresholds (a binned engagement: each column 1 below its threshold, else 0)
ENGAGEMENT_BINS = (0.25, 0.4)
INPUTS: tuple[str, ...] = (*FEATURES, *(f"engagement<{b}" for b in ENGAGEMENT_BINS))
D_STILL = 1e-6  # m: a finger whose d changes less keeps its contact point
NO_ANGLES_DEG = 90.0  # a state without finger angles: far from parallel, no margin


def _angles(
    problem: Problem, s: GraspState, fixed: str | None = None
) -> tuple[float, float] | None:
    return problem.angles(s, fixed)


def _skew_deg(problem: Problem, s: GraspState) -> float:
    import math

    a = _angles(problem, s)
    return NO_ANGLES_DEG if a is None else math.degrees(abs(a[0] - a[1]))


def _chain_gap_deg(problem: Problem, s: GraspState) -> float:
    import math

    a, b = _angles(problem, s, "left"), _angles(problem, s, "right")
    if a is None or b is None:
        return 0.0  # one chain only: nothing to switch between
    return math.degrees(max(abs(a[0] - b[0]), abs(a[1] - b[1])))


def _joint_margin_deg(problem: Problem, s: GraspState) -> float:
    import math

    a = _angles(problem, s)
    if a is None:
        return 0.0
    h = problem.hand
    return max(0.0, math.degrees(min(h.theta_left_max - a[0], a[1] - h.theta_right_min)))


def _engagement(problem: Problem, s: GraspState) -> float:
    full = problem.hand.pad_height * problem.hand.pad_height  # a square patch of pad
    areas = [problem.space.contact(s.grasp, side, s.d(side), s.z).area for side in SIDES]
    return min(1.0, min(areas) / full) if full > 0 else 0.0


def step_features(problem: Problem, before: GraspState, after: GraspState) -> dict[str, float]:
    """The step's features (FEATURES, in their units)."""
    L = problem.hand.finger_length
    d_max = max(before.d_left, before.d_right, after.d_left, after.d_right)
    g = problem.space.grasps[before.grasp]
    still = [
        max(before.d(s), after.d(s)) for s in SIDES if abs(before.d(s) - after.d(s)) <= D_STILL
    ]
    return {
        "tip_margin_mm": (L - d_max) * 1e3,
        "held_tip_margin_mm": (L - max(still or [d_max])) * 1e3,
        "skew_deg": max(_skew_deg(problem, before), _skew_deg(problem, after)),
        "chain_gap_deg": _chain_gap_deg(problem, before),
        "joint_margin_deg": _joint_margin_deg(problem, after),
        "engagement": min(_engagement(problem, before), _engagement(problem, after)),
        "width_mm": g.width * 1e3,
        "edge_radius_mm": _edge_radius(problem) * 1e3,
    }


def _edge_radius(problem: Problem) -> float:
    """The object's rounded edges' radius (m): its shape's `round_edges`, 0 without."""
    try:
        r = float((problem.obj.shape or {}).get("round_edges") or 0.0)
    except (TypeError, ValueError):
        return 0.0
    return r if r > 0 else 0.0


def inputs(feats: dict[str, Any]) -> list[float]:
    """A step's model inputs (INPUTS): its features, then the engagement bins."""
    e = float(feats["engagement"])
    return [*(float(feats[k]) for k in FEATURES), *(1.0 if e < b else 0.0 for b in ENGAGEMENT_BINS)]


def row(family: str, feats: dict[str, Any]) -> list[float]:
    """The model's input vector: per family its indicator, then its indicator times each
    input (each family its own intercept and slopes)."""
    x = inputs(feats)
    out: list[float] = []
    for fam in FAMILIES:
        on = 1.0 if fam == family else 0.0
        out.append(on)
        out += [on * v for v in x]
    return out


def column_names() -> list[str]:
    return [n for fam in FAMILIES for n in (fam, *(f"{fam}:{k}" for k in INPUTS))]
