"""`unfold` never overestimates: checked against exact costs-to-go on every reachable node."""

from __future__ import annotations

import math

import pytest

from vftwin.planner.api import make_problem
from vftwin.planner.exact import exact_costs_to_go
from vftwin.plugins import registry

CASES = [
    "rectangular_prism_small/4",  # slides only
    "square_prism/3",  # rotation and pivot
    "hexagonal_prism_tall/2",  # hexagonal prism: 60-degree rotations, moves
    "rectangular_prism_curved/2",  # moves down and a rotation
]


@pytest.mark.parametrize("tid", CASES)
def test_unfold_is_admissible(tid):
    p = make_problem(tid)
    exact = exact_costs_to_go(p)
    h = registry().get("heuristic", "unfold").make(p)
    assert len(exact) > 100
    finite = 0
    for (state, _mem), cost in exact.items():
        est = h(state, None, None)
        assert est <= cost + 1e-9, (state, est, cost)
        finite += math.isfinite(cost)
    assert finite > 10
    # and it is informative: exact at the start for these tasks' optimal plans is not 0
    assert h(p.start, None, None) > 0


def test_paper_heuristic_is_not_admissible_somewhere():
    p = make_problem("rectangular_prism_small/4")
    exact = exact_costs_to_go(p)
    h = registry().get("heuristic", "paper").make(p)
    assert any(h(s, None, None) > c + 1e-9 for (s, _m), c in exact.items() if math.isfinite(c))
