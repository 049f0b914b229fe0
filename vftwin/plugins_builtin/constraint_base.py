"""What every built-in constraint shares (plugins may subclass it too): the fields the
planner reads (`vftwin.plugin_types.Constraint`), with the defaults nearly all of them take,
and the one place that lets a constraint judge only some families of primitives.

A subclass sets `name` and `description` (and `families`, `uses_last_action` where they
differ) and writes `judge`, which `check` calls for the primitives of its families only:

    @dataclass(frozen=True)
    class PadsDry(ConstraintBase):
        name: str = "pads_dry"
        description: str = "..."
        families: frozenset[str] | None = frozenset({"slide"})

        def judge(self, problem, parent, action, child, parent_action):
            return None if ... else "why not, in one line"
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

from vftwin.model.grasp import GraspState
from vftwin.planner.problem import Problem

T = TypeVar("T")


def per_problem(problem: Problem, name: str, build: Callable[[], T]) -> T:
    """A table of the problem's primitives, built once per problem (every successor asks)."""
    got = problem.__dict__.get(name)
    if got is None:
        got = problem.__dict__[name] = build()
    return got


def family_of(problem: Problem, action: str | None) -> str | None:
    """The family of the problem's primitive named `action` (None: no such primitive)."""
    fams = per_problem(problem, "_constraint_families",
                       lambda: {p.name: p.family for p in problem.primitives})
    return fams.get(action) if action is not None else None


@dataclass(frozen=True)
class ConstraintBase:
    name: str = ""
    description: str = ""
    default_enabled: bool = True
    uses_last_action: bool = False  # True: `judge` reads parent_action (the search keys on it)
    families: frozenset[str] | None = None  # judges only these families; None: every primitive

    def check(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        """None when the step from `parent` by `action` to `child` is allowed, else why not.
        Primitives of other families than `families` pass unjudged (the search does not ask
        for them either: vftwin.planner.search.constraints_for; the explanation may)."""
        if self.families is not None and family_of(problem, action) not in self.families:
            return None
        return self.judge(problem, parent, action, child, parent_action)

    def judge(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        raise NotImplementedError(f"constraint {self.name!r} writes no judge()")
