"""Built-in constraints: workspace limits, nothing after a pivot, a minimum contact area."""

from __future__ import annotations

from dataclasses import dataclass

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import SIDES, GraspState
from vftwin.planner.problem import Problem
from vftwin.plugins_builtin.constraint_base import ConstraintBase


@dataclass(frozen=True)
class Workspace(ConstraintBase):
    name: str = "workspace"
    description: str = "each finger's d within the hand's [d_min, d_max]"

    def judge(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        h = problem.hand
        for side in SIDES:
            d = child.d(side)
            if not h.d_in_range(d):
                return f"d_{side} = {d:.4f} m outside [{h.d_min}, {h.d_max}]"
        return None


@dataclass(frozen=True)
class NothingAfterPivot(ConstraintBase):
    name: str = "nothing_after_pivot"
    description: str = "the authors allow no primitive after a pivot"
    uses_last_action: bool = True
    ends_plan: tuple[str, ...] = ("pivot",)  # nothing follows: the lattice need not snap it

    def judge(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        return "no primitive after a pivot" if parent_action == "pivot" else None

    def memory(self, action: str | None) -> bool:
        """All this constraint needs a search node to remember of its last action."""
        return action == "pivot"


@dataclass(frozen=True)
class MinContactArea(ConstraintBase):
    name: str = "min_contact_area"
    description: str = "each pad keeps at least problem.min_contact_area (m^2) of contact"

    def judge(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        for c in problem.space.contacts(child):
            if c.area < problem.min_contact_area:
                return f"contact on face {c.face} is {c.area * 1e6:.0f} mm^2"
        return None


@hookimpl
def vftwin_register_constraints(register) -> None:
    register(Workspace())
    register(NothingAfterPivot())
    register(MinContactArea())
