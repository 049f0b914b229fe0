"""Replaying an action sequence through a problem's transition model and constraints."""

from __future__ import annotations

from collections.abc import Sequence

from vftwin.errors import InfeasibleError, PluginError
from vftwin.model.grasp import GraspState
from vftwin.planner import explain
from vftwin.planner.problem import Problem
from vftwin.plugin_calls import plugin_call


def replay(problem: Problem, actions: Sequence[str], start: GraspState | None = None,
           last: str | None = None) -> tuple[list[GraspState], str | None]:
    """Apply `actions` from `start` (default: the problem's start; `last`: the action before
    it, for the constraints that read it) through the transition model and constraints.

    Returns (states, failure): the states reached, `start` first, and the first infeasible
    step named with its reason, or None. A plugin that raises is a PluginError naming it."""
    prims = {p.name: p for p in problem.primitives}
    states = [problem.start if start is None else start]
    for i, a in enumerate(actions):
        if a not in prims:
            raise InfeasibleError(f"step {i}: unknown primitive {a!r}")
        child = plugin_call(f"primitive {a!r} successor()", prims[a].successor, problem,
                            states[-1])
        if child is None:
            why = explain.own_reason(problem, prims[a], states[-1])
            return states, f"step {i} ({a}): infeasible in our model: {why}"
        if not isinstance(child, GraspState):
            raise PluginError(f"primitive {a!r} successor() returned {child!r} of type "
                              f"{type(child).__name__}: expected a GraspState or None")
        for c in problem.constraints:
            why = plugin_call(f"constraint {c.name!r} check()", c.check, problem, states[-1],
                              a, child, last)
            if why:
                return states, f"step {i} ({a}): constraint {c.name}: {why}"
        states.append(child)
        last = a
    return states, None
