"""What every built-in constraint shares (plugins may subclass it too): the fields the
planner reads (`vftwin.plugin_types.Constraint`), with the defaults nearly all of them take,
and the one place that lets a constraint judge only some families of primitives.

A subclass names itself and its families in the class line, describes itself in its
docstring (the `description`, on one line) and writes `judge`, which `check` calls for the
primitives of its families only, with the step asked about as one `Step` record:

    class PadsDry(ConstraintBase, name="pads_dry", families=("slide",)):
        \"\"\"a slide needs dry pads\"\"\"

        def judge(self, step: Step) -> str | None:
            return None if ... else "why not, in one line"
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import ClassVar, NamedTuple, TypeVar

from vftwin.model.grasp import GraspState
from vftwin.planner.problem import Problem

T = TypeVar("T")


def per_problem(problem: Problem, name: str, build: Callable[[Problem], T]) -> T:
    """A table of the problem's primitives, `build(problem)` once per problem (every
    successor asks: `build` is a plain function, so asking makes no closure)."""
    got = problem.__dict__.get(name)
    if got is None:
        got = problem.__dict__[name] = build(problem)
    return got


def _families(problem: Problem) -> dict[str, str]:
    return {p.name: p.family for p in problem.primitives}


def family_of(problem: Problem, action: str | None) -> str | None:
    """The family of the problem's primitive named `action` (None: no such primitive)."""
    return per_problem(problem, "_constraint_families", _families).get(action)


class Step(NamedTuple):
    """The step a constraint judges: from `parent` by the primitive `action` to `child`,
    `last` the action that reached `parent` (None at the start)."""

    problem: Problem
    parent: GraspState
    action: str
    child: GraspState
    last: str | None

    def ends(self) -> tuple[tuple[str, GraspState], tuple[str, GraspState]]:
        """The step's two states, each with the word that says which: ("before", parent),
        ("after", child) (a message adds the family: "before the slide")."""
        return ("before", self.parent), ("after", self.child)


_new = tuple.__new__


class ConstraintBase:
    """A constraint whose class line carries its name, families and memory, and whose
    docstring is its description; equal to any other instance of its class."""

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    default_enabled: ClassVar[bool] = True
    uses_last_action: ClassVar[bool] = False  # True: `judge` reads step.last (a search key)
    families: ClassVar[frozenset[str] | None] = None  # judges only these; None: every primitive

    def __init_subclass__(cls, name: str = "", families: Iterable[str] | None = None,
                          uses_last_action: bool = False, default_enabled: bool = True,
                          **kw: object) -> None:
        super().__init_subclass__(**kw)
        if name:
            cls.name, cls.description = name, " ".join((cls.__doc__ or "").split())
            cls.families = None if families is None else frozenset(families)
            cls.uses_last_action, cls.default_enabled = uses_last_action, default_enabled

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self)

    def __hash__(self) -> int:
        return hash(type(self))

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r})"

    def check(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        """None when the step from `parent` by `action` to `child` is allowed, else why not.
        Primitives of other families than `families` pass unjudged (the search does not ask
        for them either: vftwin.planner.search.constraints_for; the explanation may)."""
        if self.families is not None and family_of(problem, action) not in self.families:
            return None
        # tuple.__new__: the record without NamedTuple's Python-level __new__ (this runs for
        # every generated state and constraint: 10 000 times in a plan of 400 expansions)
        return self.judge(_new(Step, (problem, parent, action, child, parent_action)))

    def judge(self, step: Step) -> str | None:
        raise NotImplementedError(f"constraint {self.name!r} writes no judge()")
