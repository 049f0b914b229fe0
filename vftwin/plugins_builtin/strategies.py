"""Search strategies: one best-first loop, ordered by a priority function g + w h."""

from __future__ import annotations

from dataclasses import dataclass

from vftwin.hookspecs import hookimpl


@dataclass(frozen=True)
class AStar:
    name: str = "astar"
    description: str = "A*: f = g + h (optimal with an admissible heuristic)"
    optimal_with_admissible: bool = True

    def priority(self, g: float, h: float, weight: float) -> float:
        return g + h


@dataclass(frozen=True)
class WeightedAStar:
    name: str = "weighted-astar"
    description: str = "weighted A*: f = g + w h (cost at most w x optimal)"
    optimal_with_admissible: bool = False

    def priority(self, g: float, h: float, weight: float) -> float:
        return g + weight * h


@dataclass(frozen=True)
class Greedy:
    name: str = "greedy"
    description: str = "greedy best-first: f = h"
    optimal_with_admissible: bool = False

    def priority(self, g: float, h: float, weight: float) -> float:
        return h


@dataclass(frozen=True)
class Dijkstra:
    name: str = "dijkstra"
    description: str = "uniform-cost search: f = g (optimal, ignores the heuristic)"
    optimal_with_admissible: bool = True

    def priority(self, g: float, h: float, weight: float) -> float:
        return g


@hookimpl
def vftwin_register_strategies(register) -> None:
    for s in (AStar(), WeightedAStar(), Greedy(), Dijkstra()):
        register(s)
