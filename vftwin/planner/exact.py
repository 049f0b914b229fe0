"""Exact costs-to-go by exhaustive search: the ground truth heuristics are tested against.

Enumerates every search node reachable from the start (state, plus the last action when a
constraint depends on it), then runs Dijkstra backwards from the goal nodes.
"""

from __future__ import annotations

import heapq
import math
from collections import deque

from vftwin.errors import VftwinError
from vftwin.model.grasp import GraspState, with_palm
from vftwin.planner.problem import Problem
from vftwin.planner.search import Key, history_memory
from vftwin.plugin_calls import plugin_call, plugin_number


def reachable_graph(
    problem: Problem, max_nodes: int = 500_000
) -> dict[Key, list[tuple[Key, float]]]:
    memory = history_memory(problem)
    costs = [plugin_number(f"primitive {p.name!r} cost()",
                           plugin_call(f"primitive {p.name!r} cost()", p.cost, problem))
             for p in problem.primitives]
    start: Key = (problem.start, memory(None, problem.start))
    edges: dict[Key, list[tuple[Key, float]]] = {}
    last_of: dict[Key, str | None] = {start: None}
    q = deque([start])
    seen = {start}
    while q:
        key = q.popleft()
        state = key[0]
        last = last_of[key]
        out = edges.setdefault(key, [])
        if problem.is_goal(state):
            continue  # the search stops at goals; paths through them are never cheaper
        here = problem.at_state(state)  # an actuated palm: the problem at its width
        for prim, c in zip(problem.primitives, costs, strict=True):
            child = prim.successor(here, state)
            if child is None:
                continue
            if state.__class__ is not GraspState and child.__class__ is GraspState:
                child = with_palm(child, state.palm)  # as the search: the width is kept
            there = problem.at_state(child)
            if any(
                con.check(there, state, prim.name, child, last) for con in problem.constraints
            ):
                continue
            ck: Key = (child, memory(prim.name, child))
            extra = problem.step_cost  # a step-cost plugin's term, as the search adds it
            out.append((ck, c if extra is None else c + float(extra(prim, state, child))))
            if ck not in seen:
                seen.add(ck)
                last_of[ck] = prim.name
                if len(seen) > max_nodes:
                    raise VftwinError(f"more than {max_nodes} reachable nodes")
                q.append(ck)
    return edges


def exact_costs_to_go(problem: Problem, max_nodes: int = 500_000) -> dict[Key, float]:
    edges = reachable_graph(problem, max_nodes)
    rev: dict[Key, list[tuple[Key, float]]] = {k: [] for k in edges}
    for k, outs in edges.items():
        for ck, c in outs:
            rev.setdefault(ck, []).append((k, c))
    dist = {k: math.inf for k in rev}
    heap = []
    for i, k in enumerate(rev):
        if problem.is_goal(k[0]):
            dist[k] = 0.0
            heap.append((0.0, i, k))
    heapq.heapify(heap)
    n = len(heap)
    while heap:
        d, _, k = heapq.heappop(heap)
        if d > dist[k]:
            continue
        for pk, c in rev[k]:
            nd = d + c
            if nd < dist[pk]:
                dist[pk] = nd
                n += 1
                heapq.heappush(heap, (nd, n, pk))
    return dist
