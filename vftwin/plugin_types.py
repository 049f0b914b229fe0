"""The protocols plugins implement (what `register` accepts for each hook)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    from vftwin.model.grasp import GraspState
    from vftwin.planner.problem import Problem
    from vftwin.schemas.plan import PlanStep, StepCommand
    from vftwin.twin.executor import Execution


@runtime_checkable
class Primitive(Protocol):
    """A primitive. Optional, not part of the protocol's required members (a primitive
    without it works as before):

    * `blocked(self, problem, state) -> str | None`: a one-line reason why `successor`
      returns None from `state` (e.g. "a move needs the pad centre 40 mm above the table;
      it is at 22.5 mm and this 45 mm tall object allows at most 30 mm"), None when it does
      not. The planner calls it only to explain a task without a plan (the start's blocked
      primitives, an example of each kind of cut: `vftwin/planner/explain.py`), never in
      the search. Without it the explanation says the primitive gave no reason.
    * `landing(self, problem, state) -> GraspState | None`: where the model puts the object
      before the lattice snap (the plan file's `snap`).
    * `command` returns the step's `StepCommand` record (the built-ins do) or a mapping of
      its fields (validated into one; an invalid one is the plugin's error, naming it).
    * `keeps_faces: bool`: True when the primitive never changes the faces the pads touch
      (as slides and moves do). An infeasible task's explanation names goals on faces no
      pad can ever touch only when every primitive of a family the planner does not know
      declares it (`vftwin/planner/explain.py`).
    """

    name: str
    family: str  # slide | rotate | move | pivot | ... (the cost table's key)
    reference_cost: float  # one step of this family, in the reference's units (slide = 1)
    per_metre: bool  # the cost scales with the resolution (a step of 5 mm costs reference_cost)

    def cost(self, problem: Problem) -> float: ...

    def successor(self, problem: Problem, state: GraspState) -> GraspState | None: ...

    def command(
        self, problem: Problem, before: GraspState, after: GraspState
    ) -> StepCommand | dict[str, Any]: ...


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


def unmet_assumptions(heuristic: Any, primitives: Sequence[Any], constraints: Sequence[str]
                      ) -> list[str]:
    """What a heuristic's admissibility claim rests on and does not hold here (empty: it
    holds, or the heuristic claims nothing). Heuristics without the optional method are taken
    at their word."""
    check = getattr(heuristic, "unmet_assumptions", None)
    if not getattr(heuristic, "admissible", False) or check is None:
        return []
    return list(check(primitives, constraints))


@runtime_checkable
class Strategy(Protocol):
    name: str
    description: str
    optimal_with_admissible: bool

    def priority(self, g: float, h: float, weight: float) -> float: ...


@runtime_checkable
class Executor(Protocol):
    """How the twin executes one primitive: `name` is the primitive's name; `execute` sends
    only controller commands through `twin` (the executor API, `Execution`) and reads what a
    robot could sense. `step` is the plan step record (`vftwin.schemas.plan.PlanStep`); it
    reads what to do from the step's command, never from the name."""

    name: str

    def execute(self, twin: Execution, step: PlanStep) -> None: ...


@dataclass(frozen=True)
class StepExecutor:
    """The plain `Executor`: a primitive's name and a function `(twin, step) -> None`, or
    its "module:function" path, imported on first use (registering then costs no PyBullet
    import: `plugins list` and `plan` stay light)."""

    name: str
    run: Callable[[Execution, PlanStep], None] | str
    description: str = ""

    def function(self) -> Callable[[Execution, PlanStep], None]:
        if not isinstance(self.run, str):
            return self.run
        import importlib

        mod, _, attr = self.run.partition(":")
        return getattr(importlib.import_module(mod), attr)

    def execute(self, twin: Execution, step: PlanStep) -> None:
        self.function()(twin, step)
