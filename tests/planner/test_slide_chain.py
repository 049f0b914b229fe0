"""A slide's after snapshot holds the object in the closed chain the slide keeps (flat on its
high-friction pad), the chain its command's finger angles come from (issue 9)."""

from __future__ import annotations

import pytest

from vftwin.atlas.sampling import Lattice
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.kinematics import FIXED_LEFT, FIXED_RIGHT
from vftwin.model.rules import DEFAULT_MODEL
from vftwin.planner.planfile import build_plan
from vftwin.planner.search import SearchResult


def one_step(primitive: str, d_left: float, d_right: float) -> tuple[dict, object, GraspState]:
    obj = Catalog([]).load("rectangular_prism_large")
    lat = Lattice(obj, load_hand("reference"), 0.005, DEFAULT_MODEL)
    prob = lat.problem
    gid = prob.space.grasp_id("5", (0.0, -1.0, 0.0))
    before = GraspState(gid, d_left, d_right, 0.01)
    prim = next(p for p in prob.primitives if p.name == primitive)
    after = prim.successor(prob, before)
    assert after is not None
    res = SearchResult("solved", [primitive], [before, after], 1.0)
    doc = build_plan(prob, res, strategy="test", heuristic="none", weight=1.0).to_json()
    return doc, prob, after


@pytest.mark.parametrize(("primitive", "fixed"), [("slide_left_down", FIXED_RIGHT),
                                                  ("slide_right_up", FIXED_LEFT)])
def test_after_angles_are_the_slides_chain(primitive: str, fixed: str) -> None:
    doc, prob, after = one_step(primitive, 0.045, 0.04)
    step = doc["steps"][0]
    want = prob.angles(after, fixed)
    assert step["after"]["finger_angles"] == pytest.approx(
        {"left": want[0], "right": want[1]}, abs=1e-6)
    assert step["after"]["finger_angles"] == step["finger_angles"]
    assert step["after"]["flat_on"] == fixed  # the twin places the object by it


def test_the_two_chains_differ_here() -> None:
    """Near the palm the chains are far apart (the prediction was 20-27 deg off there)."""
    _, prob, after = one_step("slide_left_down", 0.045, 0.04)
    left, right = prob.angles(after, FIXED_LEFT), prob.angles(after, FIXED_RIGHT)
    assert abs(left[0] - right[0]) > 0.2
