"""Slides regrouped by finger: fewer chain switches, the same cost and final state, every
state on the way accepted by the model and the constraints; a run the model refuses stays."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from vftwin.errors import PluginError
from vftwin.planner.api import make_problem, replay
from vftwin.planner.grouping import regroup_slides, switches
from vftwin.plugins_builtin.constraint_base import ConstraintBase, Step

ALTERNATING = ["move_down", "slide_left_up", "slide_right_up", "slide_left_up",
               "slide_right_up", "move_down"]


def _sides(actions: list[str]) -> list[str | None]:
    return [a.split("_")[1] if a.startswith("slide_") else None for a in actions]


def test_runs_of_slides_are_grouped_by_finger() -> None:
    p = make_problem("square_prism/2")
    states, why = replay(p, ALTERNATING)
    assert why is None
    acts, sts = regroup_slides(p, ALTERNATING, states)
    assert acts == ["move_down", "slide_left_up", "slide_left_up", "slide_right_up",
                    "slide_right_up", "move_down"]
    assert switches(_sides(ALTERNATING)) == 3 and switches(_sides(acts)) == 1
    assert sts[0] == states[0] and sts[-1] == states[-1] and len(sts) == len(acts) + 1
    again, why = replay(p, acts)  # the model and every constraint accept the new order
    assert why is None and again == sts
    # the finger slid along last before the plan leads
    acts, _ = regroup_slides(p, ALTERNATING[1:], states[1:], first="right")
    assert acts[:2] == ["slide_right_up", "slide_right_up"]


@dataclass(frozen=True)
class Refuse(ConstraintBase, name="test_refuse"):
    """refuses the listed states (a test constraint: `states`, (d_left, d_right) pairs)"""

    states: tuple[tuple[float, float], ...]

    def judge(self, step: Step) -> str | None:
        hit = any(abs(step.child.d_left - a) < 1e-9 and abs(step.child.d_right - b) < 1e-9
                  for a, b in self.states)
        return "refused" if hit else None


def test_a_run_the_constraints_refuse_stays_as_it_was() -> None:
    p = make_problem("square_prism/2")
    states, why = replay(p, ALTERNATING)
    assert why is None
    s0, step = states[1], p.resolution
    # both grouped orders pass a state the alternating one never visits: two steps along one
    # finger before any along the other; refusing those two keeps the plan as it was
    p.constraints = [*p.constraints, Refuse(((s0.d_left + 2 * step, s0.d_right),
                                             (s0.d_left, s0.d_right + 2 * step)))]
    acts, sts = regroup_slides(p, ALTERNATING, states)
    assert acts == ALTERNATING and sts == states
    # refusing only one of them: the other order is taken
    p.constraints = [*p.constraints[:-1], Refuse(((s0.d_left + 2 * step, s0.d_right),))]
    acts, _ = regroup_slides(p, ALTERNATING, states)
    assert acts[1:5] == ["slide_right_up", "slide_right_up", "slide_left_up", "slide_left_up"]


class Raises(ConstraintBase, name="test_raises"):
    """raises"""

    def judge(self, step: Step) -> str | None:
        raise ValueError("boom")


def test_a_constraint_that_raises_is_a_plugin_error_naming_it() -> None:
    p = make_problem("square_prism/2")
    states, why = replay(p, ALTERNATING)
    assert why is None
    p.constraints = [*p.constraints, Raises()]
    with pytest.raises(PluginError, match="constraint 'test_raises' check\\(\\) raised "
                                          "ValueError: boom"):
        regroup_slides(p, ALTERNATING, states)
