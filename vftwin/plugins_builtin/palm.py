"""The actuated palm's planner half: widen or narrow the palm by one step (issue 33).

A hand file with a `palm_actuation` block (range, speed, force, step) has the palm width in
the planner's state (`vftwin.model.grasp.PalmState`); these primitives change it by the
block's `step`, and every other primitive keeps it. Both pads are high while the palm moves:
the object sticks to both pads, so `d_left`, `d_right` and the pad height stay, and the
fingers turn to the closed chain at the new width (docs/model.md, "The actuated palm"). The
right finger's base moves (the twin's prismatic joint), the left finger is position
controlled to its new angle and the right one squeezes with the grip torque.

Only problems of an actuated hand hold them (`needs_actuated_palm`, planner/problem.py): a
fixed palm's search, plans and costs are unchanged. The twin half (the executor) is
`vftwin.plugins_builtin.palm_executor`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import GraspState, PalmState, rnd, with_palm
from vftwin.planner.problem import Problem
from vftwin.plugins_builtin._common import NO_ARM, command
from vftwin.plugins_builtin.constraint_base import ConstraintBase, Step
from vftwin.plugins_builtin.reasons import joint_limit_reason, mm

PALM_PATH_CHECKS = 4  # widths checked along one palm step (the end included)


def palm_of(s: GraspState) -> float | None:
    return s.palm if isinstance(s, PalmState) else None


def palm_range_text(problem: Problem) -> str:
    drive = problem.hand.palm_actuation
    assert drive is not None
    return f"the palm's range [{mm(drive.lo)}, {mm(drive.hi)}]"


@dataclass(frozen=True)
class PalmStep:
    name: str
    sign: int  # +1 widen, -1 narrow
    family: str = "palm"
    reference_cost: float = 2.0  # per step (a 10 mm step of the shipped palm takes ~1 s)
    per_metre: bool = False
    needs_actuated_palm: bool = True
    pads: tuple[str, str] = ("high", "high")  # the object rides on both pads, no slip
    fixed = None  # either closed chain (both pads high)

    def cost(self, problem: Problem) -> float:
        return problem.step_costs[self.family]

    def target(self, problem: Problem, state: GraspState) -> float | None:
        drive, w = problem.hand.palm_actuation, palm_of(state)
        if drive is None or w is None:
            return None
        return rnd(w + self.sign * drive.step)

    def successor(self, problem: Problem, state: GraspState) -> GraspState | None:
        """The state at the next palm width: the same grasp, d and z (both pads high), if
        the width is within the range and the closed chain holds the object there."""
        w = self.target(problem, state)
        drive = problem.hand.palm_actuation
        if w is None or drive is None or not drive.in_range(w):
            return None
        new = with_palm(state, w)
        if problem.angles(new) is None:
            return None
        return new

    def blocked(self, problem: Problem, state: GraspState) -> str | None:
        """Why `successor` is None here, naming the palm."""
        if self.successor(problem, state) is not None:
            return None
        w = self.target(problem, state)
        if w is None:
            return f"{self.name}: the hand's palm is not actuated"
        drive = problem.hand.palm_actuation
        assert drive is not None
        if not drive.in_range(w):
            return f"{self.name} to a palm of {mm(w)}: beyond {palm_range_text(problem)}"
        new = with_palm(state, w)
        return f"{self.name} to a palm of {mm(w)}: " + joint_limit_reason(problem.at(w), new, None)

    def command(self, problem: Problem, before: GraspState, after: GraspState) -> dict[str, Any]:
        return command(
            problem,
            after,
            self.pads,
            ("position", "torque"),
            NO_ARM,
            None,
            params={"palm_width": palm_of(after), "palm_from": palm_of(before)},
        )


PALM_STEPS = (PalmStep("palm_widen", +1), PalmStep("palm_narrow", -1))


@dataclass(frozen=True)
class PalmPath(ConstraintBase, name="palm_path", families=("palm",)):
    """a palm step keeps the object held (a closed chain within the joint limits) at every
    width along the step, not only at its end (checked at quarter steps)"""

    needs_actuated_palm: bool = True

    def judge(self, step: Step) -> str | None:
        problem, parent, child = step.problem, step.parent, step.child
        w0, w1 = palm_of(parent), palm_of(child)
        if w0 is None or w1 is None or w0 == w1:
            return None
        for i in range(1, PALM_PATH_CHECKS):
            w = rnd(w0 + (w1 - w0) * i / PALM_PATH_CHECKS)
            if problem.at(w).angles(with_palm(child, w)) is None:
                return (
                    f"the palm passing {mm(w)} (from {mm(w0)} to {mm(w1)}): "
                    + joint_limit_reason(problem.at(w), with_palm(child, w), None)
                )
        return None


@hookimpl
def vftwin_register_primitives(register) -> None:
    for p in PALM_STEPS:
        register(p)


@hookimpl
def vftwin_register_constraints(register) -> None:
    register(PalmPath())
