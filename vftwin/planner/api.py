"""What other layers and the CLI call: plan a catalog task, check a start grasp, replay."""

from __future__ import annotations

import gc
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from vftwin.errors import InputError, PluginError, VftwinError
from vftwin.model.hand import load_hand
from vftwin.model.objects import ObjectModel, StartGrasp, Task
from vftwin.planner import explain, reuse
from vftwin.planner.grouping import regroup_slides
from vftwin.planner.planfile import build_plan
from vftwin.planner.problem import Problem, build_problem
from vftwin.planner.replay import replay  # noqa: F401  (part of this module's API)
from vftwin.planner.search import SearchResult, Termination, best_first
from vftwin.planner.settings import DEFAULTS, recommended_weight
from vftwin.plugin_calls import plugin_call, watchdog
from vftwin.plugins import plan_stats, registry
from vftwin.schemas.plan import PlanFile

DEFAULT_TASK = "square_prism/1"


def make_problem(
    task_id: str,
    *,
    catalog_dirs: Sequence[Path | str] | None = None,
    hand: str = DEFAULTS.hand,
    resolution: float = DEFAULTS.resolution,
    disabled_constraints: Sequence[str] = DEFAULTS.disabled_constraints,
    model: str = DEFAULTS.model,
    context: reuse.PlanningContext | None = None,
) -> Problem:
    """The problem of a catalog task; what it reuses comes from `context` (None: the
    process's default, vftwin/planner/reuse.py)."""
    ctx = reuse.context(context)
    obj, task, obj_again = ctx.catalog_task(task_id, catalog_dirs)
    the_hand, hand_again = ctx.hand(hand, obj)
    p = build_problem(
        obj, task, the_hand, resolution=resolution, disabled_constraints=disabled_constraints,
        model=model, context=ctx,
    )
    p.reused[:0] = [x for x in (obj_again, hand_again) if x]
    return p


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
    # a plugin call that does not return is cut off past the time limit (plugin_calls.py)
    with gc_paused(), watchdog(_deadline(t0, time_limit), time_limit):
        return _solve(problem, heur, heuristic, strat, weight, node_budget, time_limit, t0)


def _deadline(t0: float, time_limit: float | None) -> float | None:
    return None if time_limit is None else t0 + time_limit


@contextmanager
def gc_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off while planning: the search allocates millions of
    small objects, and each full collection would traverse every cached table of the process
    (hundreds of ms once a benchmark or a controller has planned a few dozen tasks). Nothing
    the planner builds is cyclic garbage; the collector runs again afterwards."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _solve(
    problem: Problem,
    heur: Any,
    heuristic: str,
    strat: Any,
    weight: float,
    node_budget: int | None,
    time_limit: float | None,
    t0: float,
) -> SearchResult:
    reused = list(problem.reused)
    what = f"heuristic {heuristic!r} make()"
    try:
        if getattr(heur, "reusable", False):
            hfn, again = problem.context.heuristic(heuristic, problem,
                                         lambda: plugin_call(what, heur.make, problem))
            if again:
                reused.append(again)
        else:
            hfn = plugin_call(what, heur.make, problem)
    except VftwinError:
        raise
    except Exception as e:
        raise PluginError(f"heuristic {heuristic!r} raised while preparing: {e}") from e
    if not callable(hfn):
        raise PluginError(f"{what} returned {hfn!r}: expected a function of (state, action, "
                          "parent action)")
    r = best_first(problem, hfn, strat, weight, Termination(node_budget, time_limit), t0,
                   heuristic_name=heuristic)
    r.stats["reused"] = reused
    if problem.space.misses or not any(x.startswith("heuristic:") for x in reused):
        t = time.perf_counter()  # for later processes, after this plan: not in time_s
        if problem.context.built(problem.obj, problem.hand):
            r.stats["cache_write_s"] = round(time.perf_counter() - t, 6)
    return r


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
    model: str = DEFAULTS.model,
    context: reuse.PlanningContext | None = None,
    risk: float = DEFAULTS.risk,
) -> PlanFile:
    """Plan a catalog task; returns the plan file's record (docs/formats.md; its status,
    totals and search statistics included; `to_json()` is the file's JSON). The defaults
    and the weight left open (None): vftwin.planner.settings; what it reuses: `context`
    (None: the process's default)."""
    registry()  # plugin discovery and imports: process start-up, not this task's time
    _start_up(hand)
    t0 = time.perf_counter()
    weight = recommended_weight(strategy, heuristic) if weight is None else weight
    # the plan's plugin calls (the commands after the search too) end within the time limit;
    # the collector paused from the start (reading the disk cache allocates thousands of small
    # containers, and a fresh process's first full collection traverses every import)
    with gc_paused(), watchdog(_deadline(t0, time_limit), time_limit):
        return _plan(task_id, catalog_dirs, strategy, heuristic, weight, resolution,
                     time_limit, node_budget, hand, disabled_constraints, model, t0, context,
                     risk)


def _start_up(hand: str) -> None:
    """What a process loads once for every plan, not for this task: the success model's
    module and, for a shipped hand named by name, its success model file (vftwin/risk)."""
    from vftwin.risk.cost import find_success_model

    if not Path(hand).suffix:
        find_success_model(hand)


def _plan(task_id: str, catalog_dirs: Sequence[Path | str] | None, strategy: str,
          heuristic: str, weight: float, resolution: float, time_limit: float | None,
          node_budget: int | None, hand: str, disabled_constraints: Sequence[str], model: str,
          t0: float, context: reuse.PlanningContext | None, risk: float = 0.0
          ) -> PlanFile:
    problem = make_problem(
        task_id,
        catalog_dirs=catalog_dirs,
        hand=hand,
        resolution=resolution,
        disabled_constraints=disabled_constraints,
        model=model,
        context=context,
    )
    if risk:  # lambda * -log p_success per step (vftwin/plugins_builtin/risk.py)
        problem.step_cost = registry().get("step_cost", "risk").make(problem, risk)
    result = solve(
        problem,
        strategy=strategy,
        heuristic=heuristic,
        weight=weight,
        time_limit=time_limit,
        node_budget=node_budget,
        started=t0,
    )
    if result.status == "solved" and result.actions:
        # the same cost with fewer chain switches (vftwin/planner/grouping.py)
        acts, states = regroup_slides(problem, result.actions, result.states)
        if acts != result.actions:
            result.stats["regrouped_slides"] = True
            result.actions, result.states = acts, states
    explain.explain(problem, result)  # without a plan: why (the start, the cuts), one line
    plan = build_plan(problem, result, strategy=strategy, heuristic=heuristic, weight=weight)
    stats = plan_stats(problem.primitives, [c.name for c in problem.constraints], heuristic,
                       result.actions)
    plan = plan.model_copy(update={"stats": {**plan.stats, **stats}})
    from vftwin.risk.cost import annotate  # each step's predicted success and the plan's

    return annotate(problem, plan, risk)


def check_start(obj: ObjectModel, start: StartGrasp, hand_name: str = "reference") -> None:
    """Raise InfeasibleError (with the reason) if the hand cannot hold this start grasp."""
    probe = Task(obj.name, "_check", start, goals=())
    # a problem without goals: only the start is examined
    Problem(obj=obj, hand=load_hand(hand_name), task=probe).check_start(where=f"object {obj.name}")
