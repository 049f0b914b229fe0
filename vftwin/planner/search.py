"""One best-first search loop; strategies differ only in their priority function.

Nodes go on the heap as (priority, -g, counter, key) so states are never compared. A node
is goal-tested when it is popped (so A* with an admissible heuristic returns an optimal
plan), and re-opened when a cheaper path to it turns up (inconsistent heuristics).
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import Any

from vftwin.errors import PluginError
from vftwin.model.grasp import GraspState
from vftwin.planner.problem import Problem
from vftwin.plugin_calls import plugin_call
from vftwin.plugin_types import HeuristicFn, Strategy

SOLVED, PARTIAL, INFEASIBLE = "solved", "partial", "infeasible"
INF = float("inf")


@dataclass
class Termination:
    """When to stop: a node budget (expansions), a time limit (s), a caller's cancel."""

    node_budget: int | None = 2_000_000
    time_limit: float | None = None
    cancel: Callable[[], bool] | None = None

    def reason(self, expanded: int, started: float) -> str | None:
        if self.node_budget is not None and expanded >= self.node_budget:
            return f"node budget of {self.node_budget} expansions reached"
        if self.time_limit is not None and time.perf_counter() - started > self.time_limit:
            return f"time limit of {self.time_limit} s reached"
        if self.cancel is not None and self.cancel():
            return "cancelled"
        return None


@dataclass
class SearchResult:
    status: str
    actions: list[str]
    states: list[GraspState]  # start state first, one per action after it
    cost: float
    stats: dict[str, Any] = field(default_factory=dict)
    message: str = ""

    @property
    def final(self) -> GraspState:
        return self.states[-1]


Key = tuple[GraspState, Hashable]


def history_memory(problem: Problem) -> Callable[[str | None], Hashable]:
    """What of the last action a node must remember: only what history-dependent
    constraints ask for (`memory(action)`), so nodes are not split by irrelevant history."""
    cons = [c for c in problem.constraints if c.uses_last_action]
    if not cons:
        return lambda a: None
    fns = [getattr(c, "memory", None) or (lambda a: a) for c in cons]
    return lambda a: tuple(f(a) for f in fns)


def best_first(
    problem: Problem,
    heuristic: HeuristicFn,
    strategy: Strategy,
    weight: float = 1.0,
    termination: Termination | None = None,
    started: float | None = None,
) -> SearchResult:
    term = termination or Termination()
    t0 = started if started is not None else time.perf_counter()
    prims = problem.primitives
    costs = [float(plugin_call(f"primitive {p.name!r} cost()", p.cost, problem)) for p in prims]
    constraints = problem.constraints
    memory = history_memory(problem)
    prio = strategy.priority

    def h_of(s: GraspState, a: str | None, pa: str | None) -> float:
        try:
            return float(heuristic(s, a, pa))
        except Exception as e:
            raise PluginError(f"heuristic raised on {s}: {type(e).__name__}: {e}") from e

    start = problem.start
    k0: Key = (start, memory(None))
    g_best: dict[Key, float] = {k0: 0.0}
    last_of: dict[Key, str | None] = {k0: None}
    parent: dict[Key, tuple[Key, str] | None] = {k0: None}
    h0 = h_of(start, None, None)
    # h = inf is a proof that no plan continues from a state (a dead end): never queued
    heap: list[tuple[float, float, int, Key]] = (
        [(prio(0.0, h0, weight), 0.0, 0, k0)] if h0 != INF else []
    )
    counter = 1
    expanded = generated = reopened = dead_ends = 0
    best_partial: tuple[float, Key] = (problem.objective(start, 0.0), k0)
    stop_reason = None

    while heap:
        _, neg_g, _, key = heapq.heappop(heap)
        g = -neg_g
        if g > g_best[key] + 1e-9:
            continue  # stale entry
        state = key[0]
        last = last_of[key]
        if problem.is_goal(state):
            r = _result(SOLVED, key, parent, g_best, expanded, generated, reopened, t0, "")
            r.stats["dead_ends"] = dead_ends
            return r
        stop_reason = term.reason(expanded, t0)
        if stop_reason:
            break
        expanded += 1
        for prim, c in zip(prims, costs, strict=True):
            try:
                child = prim.successor(problem, state)
            except Exception as e:
                raise PluginError(
                    f"primitive {prim.name!r} raised on {state}: {type(e).__name__}: {e}"
                ) from e
            if child is None:
                continue
            ok = True
            for con in constraints:
                try:
                    why = con.check(problem, state, prim.name, child, last)
                except Exception as e:
                    raise PluginError(
                        f"constraint {con.name!r} raised: {type(e).__name__}: {e}"
                    ) from e
                if why is not None:
                    ok = False
                    break
            if not ok:
                continue
            generated += 1
            ck: Key = (child, memory(prim.name))
            ng = g + c
            old = g_best.get(ck)
            if old is not None and ng >= old - 1e-9:
                continue
            if old is not None:
                reopened += 1
            g_best[ck] = ng
            parent[ck] = (key, prim.name)
            last_of[ck] = prim.name
            obj = problem.objective(child, ng)
            if obj < best_partial[0]:
                best_partial = (obj, ck)
            hc = h_of(child, prim.name, last)
            if hc == INF:
                dead_ends += 1
                continue
            f = prio(ng, hc, weight)
            heapq.heappush(heap, (f, -ng, counter, ck))
            counter += 1
    if stop_reason is None:
        # no plan: return the start; the closest state found is kept in the statistics
        msg = "search space exhausted: no sequence of primitives reaches the goal regions"
        if h0 == INF:
            msg = ("no sequence of primitives reaches the goal regions: the heuristic's lower "
                   "bound is infinite at the start (no search needed)")
        elif dead_ends:
            msg += f" ({dead_ends} states cut by the heuristic's proof that no plan continues)"
        closest = _result(INFEASIBLE, best_partial[1], parent, g_best, expanded, generated,
                          reopened, t0, msg)
        r = _result(INFEASIBLE, k0, parent, g_best, expanded, generated, reopened, t0, msg)
        r.stats["dead_ends"] = dead_ends
        r.stats["closest"] = {
            "actions": closest.actions,
            "cost": closest.cost,
            "overlap": problem.overlaps(closest.final),
        }
        return r
    msg = f"{stop_reason}; returning the best state by the paper's objective"
    r = _result(PARTIAL, best_partial[1], parent, g_best, expanded, generated, reopened, t0, msg)
    r.stats["dead_ends"] = dead_ends
    return r


def _result(
    status: str,
    key: Key,
    parent: dict,
    g_best: dict,
    expanded: int,
    generated: int,
    reopened: int,
    t0: float,
    msg: str,
) -> SearchResult:
    actions: list[str] = []
    states: list[GraspState] = []
    k: Key | None = key
    while k is not None:
        states.append(k[0])
        link = parent[k]
        if link is None:
            break
        k, a = link
        actions.append(a)
    actions.reverse()
    states.reverse()
    stats = {
        "expanded": expanded,
        "generated": generated,
        "reopened": reopened,
        "time_s": time.perf_counter() - t0,
    }
    return SearchResult(status, actions, states, g_best[key], stats, msg)
