"""A rotation's plan step holds the object in the closed chain the roll ends in: flat on the
position pad (the left for cw, the right for ccw), where the twin's roll stops. With either
chain (the left tried first) every ccw rotation was predicted flat on the left pad, off by
the fingers' skew: the large prism's ccw rolls in the atlas were "off target" by 10-17 deg of
orientation while their d landed within 2 mm (issue 9)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vftwin.atlas.classify import Tolerances, classify
from vftwin.atlas.sampling import Lattice, Sample
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.kinematics import FIXED_LEFT, FIXED_RIGHT
from vftwin.twin.trial import run_trial

# rectangular_prism_large, faces 4/2, distal +y: rolls from fingers 10 deg apart
START = {"rotate_ccw": ("4", (0.0, 1.0, 0.0), 0.05, 0.09, -0.01),
         "rotate_cw": ("4", (0.0, 1.0, 0.0), 0.075, 0.04, -0.005)}


def _lattice() -> Lattice:
    return Lattice(Catalog([]).load("rectangular_prism_large"), load_hand("reference"))


def _sample(lat: Lattice, primitive: str) -> tuple[Sample, GraspState]:
    left, distal, dl, dr, z = START[primitive]
    p = lat.problem
    s = GraspState(p.space.grasp_id(left, np.array(distal)), dl, dr, z)
    prim = next(x for x in lat.primitives if x.name == primitive)
    child, why = lat.verdict(prim, s)
    assert child is not None and why is None, why
    return Sample("rotate", primitive, s, True, None), child


@pytest.mark.parametrize(("primitive", "fixed"), [("rotate_ccw", FIXED_RIGHT),
                                                  ("rotate_cw", FIXED_LEFT)])
def test_after_angles_are_the_position_pads_chain(primitive: str, fixed: str) -> None:
    lat = _lattice()
    smp, after = _sample(lat, primitive)
    plan = lat.plan_for(smp)
    step = plan.to_json()["steps"][0]
    want = lat.problem.angles(after, fixed)
    assert step["after"]["finger_angles"] == pytest.approx(
        {"left": want[0], "right": want[1]}, abs=1e-6)
    assert step["finger_angles"] == step["after"]["finger_angles"]


def test_the_chains_differ_after_this_roll() -> None:
    lat = _lattice()
    _, after = _sample(lat, "rotate_ccw")
    left, right = lat.problem.angles(after, FIXED_LEFT), lat.problem.angles(after, FIXED_RIGHT)
    assert abs(left[1] - right[1]) > math.radians(10)


def test_the_twin_lands_where_the_position_chain_says() -> None:
    """Measured orientation within 5 deg of the prediction (15.9 deg with the left chain)."""
    lat = _lattice()
    smp, _ = _sample(lat, "rotate_ccw")
    plan = lat.plan_for(smp)
    out = classify(run_trial(plan, arm="panda", seed=0), plan.to_json(), Tolerances())
    assert out["twin"] == "success", out
    assert out["errors"]["deg"] < 5.0 and out["errors"]["d_mm"] < 3.0, out
