"""Built-in constraints: workspace limits, nothing after a pivot, a minimum contact area."""

from __future__ import annotations

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import SIDES
from vftwin.plugins_builtin.constraint_base import ConstraintBase, Step


class Workspace(ConstraintBase, name="workspace"):
    """each finger's d within the hand's [d_min, d_max]"""

    def judge(self, step: Step) -> str | None:
        h = step.problem.hand
        for side in SIDES:
            d = step.child.d(side)
            if not h.d_in_range(d):
                return f"d_{side} = {d:.4f} m outside [{h.d_min}, {h.d_max}]"
        return None


class NothingAfterPivot(ConstraintBase, name="nothing_after_pivot", uses_last_action=True):
    """the authors allow no primitive after a pivot"""

    ends_plan: tuple[str, ...] = ("pivot",)  # nothing follows: the lattice need not snap it

    def judge(self, step: Step) -> str | None:
        return "no primitive after a pivot" if step.last == "pivot" else None

    def memory(self, action: str | None) -> bool:
        """All this constraint needs a search node to remember of its last action."""
        return action == "pivot"


class MinContactArea(ConstraintBase, name="min_contact_area"):
    """each pad keeps at least problem.min_contact_area (m^2) of contact"""

    def judge(self, step: Step) -> str | None:
        for c in step.problem.space.contacts(step.child):
            if c.area < step.problem.min_contact_area:
                return f"contact on face {c.face} is {c.area * 1e6:.0f} mm^2"
        return None


@hookimpl
def vftwin_register_constraints(register) -> None:
    for constraint in (Workspace, NothingAfterPivot, MinContactArea):
        register(constraint())
