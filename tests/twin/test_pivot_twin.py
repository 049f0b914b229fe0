"""The pivot in the twin, where the fingers are far from 90 deg (issue 9): the hand must turn
about the contact normal by the planned angle. It used to take the plan's `distal` (along the
finger) for the hand's y axis, which turned the hand about an axis 12-17 deg off the contact
normal by 92-95 deg: this square-prism pivot (fingers at 115 deg) landed 23 deg off target.
The sample is drawn with the hand it was measured with (before calibration)."""

from __future__ import annotations

import pytest

from vftwin.atlas.classify import classify
from vftwin.atlas.sampling import Lattice, Sample
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.twin.trial import run_trial


@pytest.mark.slow
def test_square_prism_pivot_with_tilted_fingers_lands_on_target() -> None:
    obj = Catalog([]).load("square_prism")
    lat = Lattice(obj, load_hand("reference-uncalibrated"), 0.005)  # the hand it was measured with
    # the atlas sample of the measurement (seed 0), given by its state: which states the
    # sampler's walks meet depends on the model's finger angles
    gid = lat.problem.space.grasp_id("1", (-1.0, 0.0, 0.0))
    state = GraspState(gid, 0.09, 0.115, 0.035)
    pivot = next(p for p in lat.primitives if p.name == "pivot")
    assert lat.verdict(pivot, state)[1] is None
    smp = Sample("pivot", "pivot", state, True, None)
    plan = lat.plan_for(smp)
    assert plan is not None
    fa = plan.start.finger_angles
    # far from 90 deg: the case the fix is about
    assert fa is not None and abs(fa.left - 1.5708) > 0.4
    res = run_trial(plan, seed=0)
    out = classify(res, plan.to_json())
    assert out["twin"] == "success", out
    assert out["errors"]["deg"] < 10.0
    assert 80.0 < out["turned_deg"] < 100.0
