"""Search strategies: one best-first loop, ordered by a priority function g + w h."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from vftwin.hookspecs import hookimpl


@dataclass(frozen=True)
class Strategy:
    """A built-in strategy: its priority f(g, h, w) of a node (the lowest is expanded
    first; w the search's weight)."""

    name: str
    description: str
    optimal_with_admissible: bool
    priority: Callable[[float, float, float], float]


STRATEGIES = (
    Strategy("astar", "A*: f = g + h (optimal with an admissible heuristic)", True,
             lambda g, h, w: g + h),
    Strategy("weighted-astar", "weighted A*: f = g + w h (cost at most w x optimal)", False,
             lambda g, h, w: g + w * h),
    Strategy("greedy", "greedy best-first: f = h", False, lambda g, h, w: h),
    Strategy("dijkstra", "uniform-cost search: f = g (optimal, ignores the heuristic)", True,
             lambda g, h, w: g),
)


@hookimpl
def vftwin_register_strategies(register) -> None:
    for s in STRATEGIES:
        register(s)
