"""Planning every paper task: A* + unfold is optimal and at most the authors' cost.

Where our transition model differs from the authors' planner the test pins the difference and
its reason (README, "Where our model differs from the authors'").
"""

from __future__ import annotations

import pytest

from vftwin.model.catalog import Catalog
from vftwin.planner.api import make_problem, replay, solve

TASKS = Catalog().task_ids()

# Reference plans whose final pivot lands 2.5-5 mm short of the goal in our model: our pivot
# turns the pads about the contact-region centre and re-derives d from the turned pad
# (MODEL.md §3), the authors' planner kept d across the pivot. Our optimal plan therefore
# needs a slide or a move more than theirs: pinned (task -> (our optimal cost, reference cost)).
COSTLIER_BECAUSE_OF_PIVOT = {
    "square_prism/4": (71.0, 67),
    "rectangular_prism_curved/3": (36.0, 35),
    "rectangular_prism_curved/4": (67.0, 63),
    "hexagonal_prism_tall/4": (71.0, 69),
}
# Tasks the authors' planner found no plan for.
NO_REFERENCE = {
    "hexagonal_prism_short/1": "solved",  # we find one: the authors' planner did not
    "hexagonal_prism_short/4": "solved",
    "rectangular_prism_large/2": "infeasible",  # both: no primitive sequence reaches it
}

# replaying reference.actions through our model: task -> (goal reached, overlap L, overlap R)
REPLAY = {
    "square_prism/1": (False, 0.80, 0.80),
    "square_prism/3": (False, 0.80, 0.80),
    "square_prism/4": (False, 0.80, 0.80),
    "rectangular_prism_curved/1": (False, 0.80, 0.80),
    "rectangular_prism_curved/3": (False, 0.89, 1.00),
    "rectangular_prism_curved/4": (False, 0.80, 0.80),
    "hexagonal_prism_tall/1": (False, 0.89, 0.89),
    "hexagonal_prism_tall/3": (False, 0.89, 0.89),
    "hexagonal_prism_tall/4": (False, 0.89, 0.89),
    "hexagonal_prism_tall/5": (False, 0.89, 0.89),
}


def reference(tid: str) -> dict:
    return Catalog().task(tid)[1].reference or {}


@pytest.mark.parametrize("tid", TASKS)
def test_astar_unfold_solves_at_most_reference_cost(tid):
    ref = reference(tid)
    r = solve(make_problem(tid, model="reference"))
    if ref.get("status") == "solved":
        assert r.status == "solved"
        if tid in COSTLIER_BECAUSE_OF_PIVOT:
            assert (r.cost, ref["cost"]) == COSTLIER_BECAUSE_OF_PIVOT[tid]
        else:
            assert r.cost <= ref["cost"]
    else:
        assert r.status == NO_REFERENCE[tid]


@pytest.mark.parametrize("tid", TASKS)
def test_astar_is_as_cheap_as_dijkstra(tid):
    a = solve(make_problem(tid, model="reference"), strategy="astar", heuristic="unfold")
    d = solve(make_problem(tid, model="reference"), strategy="dijkstra")
    assert a.status == d.status
    if a.status == "solved":
        assert a.cost == pytest.approx(d.cost)
        assert a.stats["expanded"] <= d.stats["expanded"]


@pytest.mark.parametrize("tid", [t for t in TASKS if reference(t).get("actions")])
def test_reference_plan_replay(tid):
    p = make_problem(tid, model="reference")
    states, failure = replay(p, reference(tid)["actions"])
    assert failure is None, failure  # every reference step is feasible in our model
    ov = p.overlaps(states[-1])
    got = (p.is_goal(states[-1]), round(ov["left"], 2), round(ov["right"], 2))
    assert got == REPLAY.get(tid, (True, 1.0, 1.0))


def test_other_strategies_return_plans():
    tid = "rectangular_prism_small/4"
    best = solve(make_problem(tid, model="reference")).cost
    for strat, heur, w in [
        ("weighted-astar", "unfold", 3.0),
        ("greedy", "unfold", 1.0),
        ("weighted-astar", "paper", 100.0),
        ("astar", "zero", 1.0),
    ]:
        r = solve(make_problem(tid, model="reference"), strategy=strat, heuristic=heur, weight=w)
        assert r.status == "solved" and r.cost >= best
        assert r.cost <= (w if strat == "weighted-astar" and heur == "unfold" else 1e9) * best


def test_partial_when_budget_runs_out():
    r = solve(make_problem("square_prism/1", model="reference"), node_budget=50)
    assert r.status == "partial" and "node budget" in r.message
    assert r.stats["expanded"] == 50


def test_time_limit_is_honoured():
    r = solve(make_problem("square_prism/1", model="reference"), strategy="dijkstra",
              time_limit=0.05)
    assert r.status == "partial" and "time limit" in r.message
    assert r.stats["time_s"] < 1.0


@pytest.mark.parametrize("tid", ["rectangular_prism_small/4", "square_prism/3"])
def test_finer_resolution_is_never_costlier(tid):
    """Costs are per metre for slides and moves (a 5 mm slide costs 1): halving the resolution
    keeps every coarse plan available at the same cost, so the optimum cannot rise."""
    coarse = solve(make_problem(tid, model="reference")).cost
    fine = solve(make_problem(tid, resolution=0.0025, model="reference")).cost
    assert fine <= coarse + 1e-9
