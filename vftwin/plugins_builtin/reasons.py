"""One-line reasons why a built-in primitive has no successor (the optional `blocked`).

Shared by the slides, moves, pivot (and the rotations): the joint limits a chain would need
to pass, and the pad's height above the table against a clearance. Lengths in mm and angles
in rad in the text, as the hand file gives them.
"""

from __future__ import annotations

from vftwin.model.grasp import GraspState
from vftwin.model.kinematics import FIXED_LEFT, FIXED_RIGHT, unlimited
from vftwin.planner.problem import Problem

CHAIN = {FIXED_LEFT: "the object fixed to the left pad", FIXED_RIGHT:
         "the object fixed to the right pad", None: "either closed chain"}


def mm(x: float) -> str:
    return f"{x * 1e3:.3g} mm"


def joint_limit_reason(problem: Problem, s: GraspState, fixed: str | None = None) -> str:
    """Why no finger angles within the joint limits hold `s` (with `fixed`'s chain, or
    either): the angle the chain would need against the limit it passes, or that no chain
    closes at all (the object too wide or too narrow for these d)."""
    h = problem.hand
    w = problem.space.grasps[s.grasp].width
    free = unlimited(h)
    a = problem.space.chain_angles(free, s.grasp, s.d_left, s.d_right, fixed,
                                   problem.rules.closed_chain)
    at = f"d_left = {mm(s.d_left)}, d_right = {mm(s.d_right)}"
    if a is None:
        return (f"no closed chain ({CHAIN[fixed]}) holds this {mm(w)} wide object at {at}, "
                "whatever the joint limits")
    bad = []
    if a[0] > h.theta_left_max + 1e-9:
        bad.append(f"theta_left = {a[0]:.2f} rad, above its limit {h.theta_left_max} rad")
    if a[1] < h.theta_right_min - 1e-9:
        bad.append(f"theta_right = {a[1]:.2f} rad, below its limit {h.theta_right_min} rad")
    if not bad:  # within the limits, yet refused: the chain's angles leave (0, pi)
        bad.append(f"angles {a[0]:.2f}, {a[1]:.2f} rad")
    return f"holding this {mm(w)} wide object at {at} ({CHAIN[fixed]}) needs " + " and ".join(bad)


def pad_height(problem: Problem, s: GraspState) -> tuple[float, float]:
    """(the pad centre's height above the table, the most the object allows: its top less
    half the pad, so that the pad stays on it), in metres, along the hand normal of `s`'s
    grasp."""
    g = problem.space.grasps[s.grasp]
    t = g.t_centre + s.z
    return t - g.t_min, g.height - problem.hand.pad_height / 2


def clearance_reason(problem: Problem, what: str, s: GraspState, need: float) -> str:
    """`what` needs the pad centre `need` above the table: where it is and the most this
    object allows."""
    above, most = pad_height(problem, s)
    g = problem.space.grasps[s.grasp]
    tall = f"this {mm(g.height)} tall object allows at most {mm(most)}"
    if most < need - 1e-9:
        return (f"{what} needs the pad centre {mm(need)} above the table; it is at "
                f"{mm(above)} and {tall}")
    return f"{what} needs the pad centre {mm(need)} above the table; it is at {mm(above)}"
