"""The protocols plugins implement (what `register` accepts for each hook)."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    from vftwin.model.grasp import GraspState
    from vftwin.planner.problem import Problem


@runtime_checkable
class Primitive(Protocol):
    name: str
    family: str  # slide | rotate | move | pivot | ... (the cost table's key)

    def cost(self, problem: Problem) -> float: ...

    def successor(self, problem: Problem, state: GraspState) -> GraspState | None: ...

    def command(
        self, problem: Problem, before: GraspState, after: GraspState
    ) -> dict[str, Any]: ...


@runtime_checkable
class Constraint(Protocol):
    name: str
    description: str
    default_enabled: bool
    uses_last_action: bool

    def check(
        self,
        problem: Problem,
        parent: GraspState,
        action: str,
        child: GraspState,
        parent_action: str | None,
    ) -> str | None: ...


# (state, action that reached it, the action before that) -> estimated cost-to-go
HeuristicFn = Callable[["GraspState", "str | None", "str | None"], float]


@runtime_checkable
class Heuristic(Protocol):
    name: str
    description: str
    admissible: bool

    def make(self, problem: Problem) -> HeuristicFn: ...


@runtime_checkable
class Strategy(Protocol):
    name: str
    description: str
    optimal_with_admissible: bool

    def priority(self, g: float, h: float, weight: float) -> float: ...
