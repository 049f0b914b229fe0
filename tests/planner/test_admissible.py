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


# Objects nobody tuned for (tests/planner/conftest.py): an octagonal prism (side 12 mm, no
# length a multiple of 5 mm) and a box from a noisy scan (faces tilted ~0.1 degrees, not
# rectangles in the hand's axes), from on- and off-lattice starts, with slides, rotations
# around the belt and moves. A narrower d range keeps the octagon's move task exhaustive in
# about a second.
UNTUNED = [
    ("octagon/offgrid", None),  # off-lattice start
    ("octagon/around", None),  # rotations both ways around the belt, snapped
    ("octagon/low", (0.085, 0.12)),  # a move down and a rotation
    ("scanned_box/full", None),
    ("scanned_box/mid", None),  # a move up, slides, a rotation on tilted faces
]


@pytest.mark.parametrize(("tid", "d_range"), UNTUNED)
def test_unfold_is_admissible_on_untuned_objects(untuned_catalog, tid, d_range):
    from vftwin.model.catalog import Catalog
    from vftwin.model.hand import hand_from_spec, load_hand
    from vftwin.planner.problem import build_problem

    hand = load_hand()
    if d_range is not None:
        hand = hand_from_spec({**hand.spec, "d_min": d_range[0], "d_max": d_range[1]})
    obj, task = Catalog([untuned_catalog]).task(tid)
    p = build_problem(obj, task, hand)
    exact = exact_costs_to_go(p, max_nodes=60_000)
    h = registry().get("heuristic", "unfold").make(p)
    finite = 0
    for (state, _mem), cost in exact.items():
        est = h(state, None, None)
        assert est <= cost + 1e-9, (state, est, cost)
        finite += math.isfinite(cost)
    assert finite > 100
    assert h(p.start, None, None) > 0
