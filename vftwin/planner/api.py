"""What other layers and the CLI call: plan a catalog task, check a start grasp, replay."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vftwin.errors import InfeasibleError, InputError
from vftwin.model.catalog import Catalog
from vftwin.model.hand import load_hand
from vftwin.model.objects import ObjectModel, StartGrasp, Task
from vftwin.planner.planfile import plan_document
from vftwin.planner.problem import Problem, build_problem
from vftwin.planner.search import SearchResult, Termination, best_first
from vftwin.planner.settings import DEFAULTS, recommended_weight
from vftwin.plugins import plan_stats, registry

DEFAULT_TASK = "square_prism/1"


def make_problem(
    task_id: str,
    *,
    catalog_dirs: Sequence[Path | str] | None = None,
    hand: str = DEFAULTS.hand,
    resolution: float = DEFAULTS.resolution,
    disabled_constraints: Sequence[str] = DEFAULTS.disabled_constraints,
) -> Problem:
    obj, task = Catalog(catalog_dirs).task(task_id)
    return build_problem(
        obj, task, load_hand(hand), resolution=resolution, disabled_constraints=disabled_constraints
    )


def solve(
    problem: Problem,
    *,
    strategy: str = DEFAULTS.strategy,
    heuristic: str = DEFAULTS.heuristic,
    weight: float | None = DEFAULTS.weight,
    time_limit: float | None = DEFAULTS.time_limit,
    node_budget: int | None = DEFAULTS.node_budget,
    started: float | None = None,
) -> SearchResult:
    reg = registry()
    weight = recommended_weight(strategy, heuristic) if weight is None else weight
    strat = reg.get("strategy", strategy)
    heur = reg.get("heuristic", heuristic)
    if weight <= 0:
        raise InputError(f"--weight must be > 0, got {weight}")
    t0 = started if started is not None else time.perf_counter()
    problem.check_start()
    try:
        hfn = heur.make(problem)
    except Exception as e:
        from vftwin.errors import PluginError

        raise PluginError(f"heuristic {heuristic!r} raised while preparing: {e}") from e
    return best_first(problem, hfn, strat, weight, Termination(node_budget, time_limit), t0)


def plan(
    task_id: str,
    *,
    catalog_dirs: Sequence[Path | str] | None = None,
    strategy: str = DEFAULTS.strategy,
    heuristic: str = DEFAULTS.heuristic,
    weight: float | None = DEFAULTS.weight,
    resolution: float = DEFAULTS.resolution,
    time_limit: float | None = DEFAULTS.time_limit,
    node_budget: int | None = DEFAULTS.node_budget,
    hand: str = DEFAULTS.hand,
    disabled_constraints: Sequence[str] = DEFAULTS.disabled_constraints,
) -> dict[str, Any]:
    """Plan a catalog task; returns the plan-file document (docs/formats.md). The defaults
    and the weight left open (None): vftwin.planner.settings."""
    t0 = time.perf_counter()
    weight = recommended_weight(strategy, heuristic) if weight is None else weight
    problem = make_problem(
        task_id,
        catalog_dirs=catalog_dirs,
        hand=hand,
        resolution=resolution,
        disabled_constraints=disabled_constraints,
    )
    result = solve(
        problem,
        strategy=strategy,
        heuristic=heuristic,
        weight=weight,
        time_limit=time_limit,
        node_budget=node_budget,
        started=t0,
    )
    doc = plan_document(problem, result, strategy=strategy, heuristic=heuristic, weight=weight)
    doc["stats"].update(plan_stats(problem.primitives, [c.name for c in problem.constraints],
                                   heuristic, result.actions))
    return doc


def check_start(obj: ObjectModel, start: StartGrasp, hand_name: str = "reference") -> None:
    """Raise InfeasibleError (with the reason) if the hand cannot hold this start grasp."""
    probe = Task(obj.name, "_check", start, goals=())
    # a problem without goals: only the start is examined
    Problem(obj=obj, hand=load_hand(hand_name), task=probe).check_start(where=f"object {obj.name}")


def replay(problem: Problem, actions: Sequence[str]) -> tuple[list, str | None]:
    """Apply `actions` from the start state through the transition model and constraints.

    Returns (states, failure) where failure names the first infeasible step, or None.
    """
    prims = {p.name: p for p in problem.primitives}
    states = [problem.start]
    last = None
    for i, a in enumerate(actions):
        if a not in prims:
            raise InfeasibleError(f"step {i}: unknown primitive {a!r}")
        child = prims[a].successor(problem, states[-1])
        if child is None:
            return states, f"step {i} ({a}): infeasible in our model (kinematics or limits)"
        for c in problem.constraints:
            why = c.check(problem, states[-1], a, child, last)
            if why:
                return states, f"step {i} ({a}): constraint {c.name}: {why}"
        states.append(child)
        last = a
    return states, None
