"""One best-first search loop; strategies differ only in their priority function.

Nodes go on the heap as (priority, -g, counter, key) so states are never compared. A node
is goal-tested when it is popped (so A* with an admissible heuristic returns an optimal
plan), and re-opened when a cheaper path to it turns up (inconsistent heuristics).
"""

from __future__ import annotations

import heapq
import math
import numbers
import time
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field
from typing import Any

from vftwin.errors import PluginError, VftwinError
from vftwin.model.grasp import GraspState, with_palm
from vftwin.planner import explain
from vftwin.planner.problem import Problem
from vftwin.plugin_calls import (
    PluginTimeout,
    call_site,
    late,
    plugin_call,
    plugin_number,
    timed_out,
)
from vftwin.plugin_types import HeuristicFn, Strategy

SOLVED, PARTIAL, INFEASIBLE = "solved", "partial", "infeasible"
INF = float("inf")
_NO_CHILD = object()  # a kept successor slot: the primitive has no successor there
_UNJUDGED = object()  # a kept verdict slot: not asked yet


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
    # without a plan: the first cut of each `stats.pruned_by` key (a constraint's reason, or
    # the primitive and the state it had no successor from), for explain.explain
    cuts: dict[str, Any] = field(default_factory=dict)
    closest: GraspState | None = None  # the state of stats.closest

    @property
    def final(self) -> GraspState:
        return self.states[-1]


Key = tuple[GraspState, Hashable]


def history_memory(problem: Problem) -> Callable[[str | None, GraspState], Hashable]:
    """What of the last action a node must remember, given the action and the state it led
    to: only what history-dependent constraints ask for (`memory(action)`, or
    `memory_for(problem)` returning a function of the action and the state, for an answer
    that depends on the problem or on where the action led), so nodes are not split by
    irrelevant history."""
    cons = [c for c in problem.constraints if c.uses_last_action]
    if not cons:
        return lambda a, s: None
    fns: list[Callable[[str | None, GraspState], Hashable]] = []
    for c in cons:
        make = getattr(c, "memory_for", None)
        if make is not None:
            fns.append(make(problem))
        else:
            m = getattr(c, "memory", None) or (lambda a: a)
            fns.append(lambda a, s, m=m: m(a))
    if len(fns) == 1:
        f0 = fns[0]
        return lambda a, s: (f0(a, s),)
    return lambda a, s: tuple(f(a, s) for f in fns)


def constraints_for(constraints: Sequence[Any], prim: Any) -> list[Any]:
    """The constraints that judge `prim`'s successors: those without `families` (every
    primitive) and those whose `families` hold the primitive's family."""
    fam = getattr(prim, "family", None)
    return [c for c in constraints
            if getattr(c, "families", None) is None or fam in c.families]


def _expansion_began(frame: Any) -> float | None:
    """For the watchdog (vftwin/plugin_calls.py): when the expansion that a `_Tree` method's
    plugin call belongs to began."""
    tree = frame.f_locals.get("self")
    return getattr(tree, "t_exp", None)


class _Tree:
    """The search tree of one best-first search: best costs, parents, the last action of each
    node, the open heap and the counters reported in the result's statistics.

    Every plugin result is checked where the plugin returns it (a cost: a finite number >= 0;
    a heuristic's estimate: a number >= 0, inf for a dead end; a successor: a GraspState or
    None), so a wrong one is blamed on its plugin, not on the next one to meet it."""

    def __init__(self, problem: Problem, heuristic: HeuristicFn, strategy: Strategy,
                 weight: float, t0: float, heuristic_name: str | None = None) -> None:
        self.problem, self.heuristic, self.weight, self.t0 = problem, heuristic, weight, t0
        self.h_what = f"heuristic {heuristic_name!r}" if heuristic_name else "heuristic"
        self.t_exp = time.perf_counter()  # when the current expansion began (the watchdog's)
        self.late = late()  # without a signal watchdog: the deadline checked after each call
        self.prio = strategy.priority
        self.s_what = f"strategy {getattr(strategy, 'name', '?')!r} priority()"
        self.prims = problem.primitives
        self.costs = [plugin_number(f"primitive {p.name!r} cost()",
                                    plugin_call(f"primitive {p.name!r} cost()", p.cost, problem))
                      for p in self.prims]
        # per primitive, the constraints that can cut its successors: a constraint's optional
        # `families` names the primitive families it judges (it allows every other one)
        self.cons = [constraints_for(problem.constraints, p) for p in self.prims]
        # which of them judge a step by its two states alone (not `uses_last_action`): their
        # verdicts, like the successor, are the same whenever the state is expanded again
        # (another search key of the same state: another last action, or a re-opening)
        self.free = [[not getattr(c, "uses_last_action", True) for c in cs] for cs in self.cons]
        # per expanded state, per primitive: _NO_CHILD or [successor, verdicts of `free`
        # constraints (_UNJUDGED until asked), step cost (None until asked)]; a plain
        # GraspState only (a palm state's problem depends on the state: never kept)
        self.seen: dict[GraspState, list[Any]] = {}
        self.extra = problem.step_cost  # a step-cost plugin's term (None: none)
        self.memory = history_memory(problem)
        self.k0: Key = (problem.start, self.memory(None, problem.start))
        self.g_best: dict[Key, float] = {self.k0: 0.0}
        self.last_of: dict[Key, str | None] = {self.k0: None}
        self.parent: dict[Key, tuple[Key, str] | None] = {self.k0: None}
        self.heap: list[tuple[float, float, int, Key]] = []
        self.counter = 0
        self.expanded = self.generated = self.reopened = self.dead_ends = 0
        # successors cut during the search (explain.py: pruned_by) by a constraint (by name)
        # and by a primitive's own rule (by the primitive's name), and the first cut of each
        # (the constraint's reason; the primitive and its state)
        self.pruned: dict[str, int] = {}
        self.own_pruned: dict[str, int] = {}
        self.first_cut: dict[str, Any] = {}
        self.first_own: dict[str, Any] = {}
        self.best_partial: tuple[float, Key] = (problem.objective(problem.start, 0.0), self.k0)
        self.h0 = self.h_of(problem.start, None, None)
        if self.h0 != INF:  # h = inf proves that no plan continues (a dead end): never queued
            self.push(self.k0, 0.0, self.h0)

    @call_site(_expansion_began)
    def h_of(self, s: GraspState, a: str | None, pa: str | None) -> float:
        try:
            h = self.heuristic(s, a, pa)
        except PluginTimeout:
            raise timed_out(f"{self.h_what} (its estimate of a state)") from None
        except VftwinError:
            raise
        except Exception as e:
            raise PluginError(f"{self.h_what} raised on {s}: {type(e).__name__}: {e}") from e
        if self.late is not None and time.perf_counter() > self.late:
            raise timed_out(f"{self.h_what} (its estimate of a state)")
        cls = h.__class__
        if (cls is float or cls is int) and h >= 0:  # the usual case (NaN fails the test)
            return float(h)
        return plugin_number(f"{self.h_what} on {s}", h, allow_inf=True, tol=1e-9)

    def push(self, key: Key, g: float, h: float) -> None:
        heapq.heappush(self.heap, (self.priority(g, h), -g, self.counter, key))
        self.counter += 1

    @call_site(_expansion_began)
    def priority(self, g: float, h: float) -> float:
        """The strategy's priority of a node (lowest first), checked: a number, not NaN."""
        try:
            pr = self.prio(g, h, self.weight)
        except PluginTimeout:
            raise timed_out(self.s_what) from None
        except VftwinError:
            raise
        except Exception as e:
            raise PluginError(f"{self.s_what} raised {type(e).__name__}: {e}") from e
        if self.late is not None and time.perf_counter() > self.late:
            raise timed_out(self.s_what)
        if pr.__class__ is float and pr == pr:  # the usual case (NaN is not equal to itself)
            return pr
        if isinstance(pr, numbers.Real) and not isinstance(pr, bool) and not math.isnan(pr):
            return float(pr)
        raise PluginError(f"{self.s_what} returned {pr!r} of type {type(pr).__name__}: "
                          "expected a number (not NaN)")

    def pop(self) -> tuple[Key, float] | None:
        """The next open node and its cost, skipping stale entries; None when none is left."""
        while self.heap:
            _, neg_g, _, key = heapq.heappop(self.heap)
            if -neg_g <= self.g_best[key] + 1e-9:
                return key, -neg_g
        return None

    def child(self, i: int, state: GraspState, last: str | None) -> GraspState | None:
        """The successor of `state` by the `i`-th primitive if it exists and every constraint
        that judges the primitive allows it; each cut is counted, under the constraint or the
        primitive (its own rule). A state expanded again (another search key) reuses its
        successor and the verdicts that do not read the last action: counts and the first
        cut of each kind are as if each had been asked again."""
        prim, cons = self.prims[i], self.cons[i]
        slots = None
        if state.__class__ is GraspState:
            slots = self.seen.get(state)
            if slots is None:
                slots = self.seen[state] = [None] * len(self.prims)
            slot = slots[i]
            if slot is _NO_CHILD:
                self.cut(self.own_pruned, self.first_own, prim.name, (prim, state))
                return None
            if slot is not None:
                return self.allowed(i, self.problem, state, slot[0], last, slot[1])
        child = self.successor(prim, state)
        if child is None:
            if slots is not None:
                slots[i] = _NO_CHILD
            self.cut(self.own_pruned, self.first_own, prim.name, (prim, state))
            return None
        if slots is None:  # an actuated palm: constraints judge the step at its end's width
            if child.__class__ is GraspState:
                child = with_palm(child, state.palm)  # type: ignore[attr-defined]
            return self.allowed(i, self.problem.at_state(child), state, child, last, None)
        verdicts = [_UNJUDGED] * len(cons)
        slots[i] = [child, verdicts, None]
        return self.allowed(i, self.problem, state, child, last, verdicts)

    @call_site(_expansion_began)
    def successor(self, prim: Any, state: GraspState) -> GraspState | None:
        """The primitive's successor of `state`, checked: a GraspState or None."""
        problem = self.problem
        if state.__class__ is not GraspState:  # an actuated palm: the problem at its width
            problem = problem.at_state(state)
        try:
            child = prim.successor(problem, state)
        except PluginTimeout:
            raise timed_out(f"primitive {prim.name!r} successor()") from None
        except VftwinError:
            raise
        except Exception as e:
            raise PluginError(
                f"primitive {prim.name!r} raised in successor() on {state}: "
                f"{type(e).__name__}: {e}"
            ) from e
        if self.late is not None and time.perf_counter() > self.late:
            raise timed_out(f"primitive {prim.name!r} successor()")
        if child is not None and child.__class__ is not GraspState and not isinstance(
                child, GraspState):
            raise PluginError(
                f"primitive {prim.name!r} successor() returned {child!r} of type "
                f"{type(child).__name__} on {state}: expected a GraspState or None"
            )
        return child

    def allowed(self, i: int, problem: Problem, state: GraspState, child: GraspState,
                last: str | None, verdicts: list[Any] | None) -> GraspState | None:
        """`child` if every constraint of the `i`-th primitive allows the step, else None
        (the cut counted); `verdicts` keeps those that do not read the last action."""
        name, free = self.prims[i].name, self.free[i]
        for j, con in enumerate(self.cons[i]):
            if verdicts is not None and free[j]:
                why = verdicts[j]
                if why is _UNJUDGED:
                    why = verdicts[j] = self.verdict(con, problem, state, name, child, last)
            else:
                why = self.verdict(con, problem, state, name, child, last)
            if why is not None:
                self.cut(self.pruned, self.first_cut, con.name, why)
                return None
        return child

    @call_site(_expansion_began)
    def verdict(self, con: Any, problem: Problem, state: GraspState, action: str,
                child: GraspState, last: str | None) -> str | None:
        """The constraint's verdict on one step, checked: None or a reason (a string)."""
        try:
            why = con.check(problem, state, action, child, last)
        except PluginTimeout:
            raise timed_out(f"constraint {con.name!r} check()") from None
        except VftwinError:
            raise
        except Exception as e:
            raise PluginError(
                f"constraint {con.name!r} check() raised {type(e).__name__}: {e}"
            ) from e
        if self.late is not None and time.perf_counter() > self.late:
            raise timed_out(f"constraint {con.name!r} check()")
        if why is not None and not isinstance(why, str):
            raise PluginError(
                f"constraint {con.name!r} check() returned {why!r} of type "
                f"{type(why).__name__}: expected a reason (a string) or None"
            )
        return why

    def extra_cost(self, i: int, state: GraspState, child: GraspState) -> float:
        """The problem's step cost of the step by the `i`-th primitive (kept with the
        successor: a step cost is a function of the step)."""
        slots = self.seen.get(state)
        if slots is None:  # an actuated palm's state
            return self.step_cost(self.prims[i], state, child)
        slot = slots[i]
        if slot[2] is None:
            slot[2] = self.step_cost(self.prims[i], state, child)
        return slot[2]

    @call_site(_expansion_began)
    def step_cost(self, prim: Any, state: GraspState, child: GraspState) -> float:
        """The problem's step cost of this step, checked: a finite number >= 0."""
        what = f"step cost of {prim.name!r}"
        return plugin_number(what, plugin_call(what, self.extra, prim, state, child))

    @staticmethod
    def cut(counts: dict[str, int], first: dict[str, Any], by: str, example: Any) -> None:
        """Count one successor cut by `by`; keep the first cut's example."""
        n = counts.get(by)
        if n is None:
            counts[by] = 1
            first[by] = example
        else:
            counts[by] = n + 1

    def expand(self, key: Key, g: float) -> None:
        """Generate every allowed child of `key`, queue those that improve on what is known."""
        self.expanded += 1
        last = self.last_of[key]
        state = key[0]
        g_best, parent, last_of, memory = self.g_best, self.parent, self.last_of, self.memory
        objective, h_of, priority = self.problem.objective, self.h_of, self.priority
        heap, push = self.heap, heapq.heappush
        for i, (prim, c) in enumerate(zip(self.prims, self.costs, strict=True)):
            child = self.child(i, state, last)
            if child is None:
                continue
            self.generated += 1
            action = prim.name
            ck: Key = (child, memory(action, child))
            ng = g + c if self.extra is None else g + c + self.extra_cost(i, state, child)
            old = g_best.get(ck)
            if old is not None and ng >= old - 1e-9:
                continue
            if old is not None:
                self.reopened += 1
            g_best[ck] = ng
            parent[ck] = (key, action)
            last_of[ck] = action
            obj = objective(child, ng)
            if obj < self.best_partial[0]:
                self.best_partial = (obj, ck)
            hc = h_of(child, action, last)
            if hc == INF:
                self.dead_ends += 1
                continue
            push(heap, (priority(ng, hc), -ng, self.counter, ck))  # as self.push, inlined
            self.counter += 1

    def result(self, status: str, key: Key, message: str = "") -> SearchResult:
        """The path from the start to `key`, with the search's statistics."""
        actions: list[str] = []
        states: list[GraspState] = []
        k: Key | None = key
        while k is not None:
            states.append(k[0])
            if len(states) > len(self.parent):  # costs are checked >= 0: never a cycle
                raise RuntimeError("the search tree's parent links form a cycle")
            link = self.parent[k]
            if link is None:
                break
            k, a = link
            actions.append(a)
        actions.reverse()
        states.reverse()
        stats = {
            "expanded": self.expanded,
            "generated": self.generated,
            "reopened": self.reopened,
            "dead_ends": self.dead_ends,
            "pruned_by": self.pruned_by(),
            "time_s": time.perf_counter() - self.t0,
        }
        return SearchResult(status, actions, states, self.g_best[key], stats, message)

    def path(self, key: Key) -> list[str]:
        """The actions from the start to `key`."""
        actions: list[str] = []
        link = self.parent[key]
        while link is not None:
            key, a = link
            actions.append(a)
            if len(actions) > len(self.parent):  # costs are checked >= 0: never a cycle
                raise RuntimeError("the search tree's parent links form a cycle")
            link = self.parent[key]
        return actions[::-1]

    def pruned_by(self) -> dict[str, int]:
        """The search's cuts, most first, and the heuristic's dead ends (the start included
        when its bound is already infinite)."""
        cuts = {**self.pruned, **{explain.own_rule(k): n for k, n in self.own_pruned.items()}}
        out = dict(sorted(cuts.items(), key=lambda kv: (-kv[1], kv[0])))
        dead = self.dead_ends + (self.h0 == INF)
        if dead:
            out[explain.DEAD_END] = dead
        return out

    def no_plan(self, r: SearchResult) -> SearchResult:
        """`r`, a result without a plan, with the closest state reached (`stats.closest`) and
        the first cut of each kind (`cuts`, for explain.explain)."""
        best, g = explain.closest_key(self.problem, self.g_best)
        actions = self.path(best)
        ov = self.problem.overlaps(best[0])
        r.stats["closest"] = {"actions": actions, "steps": len(actions), "cost": round(g, 9),
                              "overlap": {k: round(v, 6) for k, v in ov.items()}}
        r.closest = best[0]
        drive = self.problem.hand.palm_actuation
        if drive is not None:  # an actuated palm: the widths the search held the object at
            r.stats["palm_widths"] = sorted({k[0].palm for k in self.g_best})
        r.cuts = {**self.first_cut,
                  **{explain.own_rule(k): ex for k, ex in self.first_own.items()}}
        r.stats["time_s"] = time.perf_counter() - self.t0
        return r

    def infeasible(self) -> SearchResult:
        """No plan: the start as the result, the closest state found in the statistics."""
        msg = "search space exhausted: no sequence of primitives reaches the goal regions"
        if self.h0 == INF:
            msg = ("no sequence of primitives reaches the goal regions: the heuristic's lower "
                   "bound is infinite at the start (no search needed)")
        elif self.dead_ends:
            msg += f" ({self.dead_ends} states cut by the heuristic's proof that no plan continues)"
        return self.no_plan(self.result(INFEASIBLE, self.k0, msg))


def best_first(
    problem: Problem,
    heuristic: HeuristicFn,
    strategy: Strategy,
    weight: float = 1.0,
    termination: Termination | None = None,
    started: float | None = None,
    heuristic_name: str | None = None,
) -> SearchResult:
    """Best-first search ordered by `strategy.priority(g, h, weight)`, goal-tested on pop.
    `heuristic_name` names the heuristic in its errors."""
    term = termination or Termination()
    t0 = started if started is not None else time.perf_counter()
    tree = _Tree(problem, heuristic, strategy, weight, t0, heuristic_name)
    while (node := tree.pop()) is not None:
        key, g = node
        if problem.is_goal(key[0]):
            return tree.result(SOLVED, key)
        stop_reason = term.reason(tree.expanded, t0)
        if stop_reason:
            msg = f"{stop_reason}; returning the best state by the paper's objective"
            return tree.no_plan(tree.result(PARTIAL, tree.best_partial[1], msg))
        tree.t_exp = time.perf_counter()
        tree.expand(key, g)
    return tree.infeasible()
