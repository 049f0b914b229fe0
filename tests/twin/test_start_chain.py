"""The twin sets up a start grasp in the closed chain its finger angles belong to. A start whose
left chain leaves the joint limits is held in the right chain (the object flat on the right
pad); the twin placed every start flat on the left pad, so such a start was not the plan's,
and the large prism's cw rolls from it landed the torque pad 5-12 mm off (0 of 7 in the atlas,
seed 1) while their mirror images, from left-chain starts, landed (issue 9)."""

from __future__ import annotations

import numpy as np
import pytest

from vftwin.atlas.classify import Tolerances, classify
from vftwin.atlas.sampling import Lattice, Sample
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.kinematics import FIXED_LEFT, FIXED_RIGHT
from vftwin.twin.grasp_frames import snapshot_chain
from vftwin.twin.trial import run_trial

# rectangular_prism_large, faces 3/1 (40 mm apart), distal +x
CW_RIGHT_CHAIN = ("rotate_cw", "3", (1.0, 0.0, 0.0), 0.095, 0.06, -0.01)
CCW_LEFT_CHAIN = ("rotate_ccw", "1", (1.0, 0.0, 0.0), 0.06, 0.095, -0.01)  # its mirror image


def _case(case):
    prim_name, left, distal, dl, dr, z = case
    lat = Lattice(Catalog([]).load("rectangular_prism_large"), load_hand("reference"))
    p = lat.problem
    s = GraspState(p.space.grasp_id(left, np.array(distal)), dl, dr, z)
    prim = next(x for x in lat.primitives if x.name == prim_name)
    _, why = lat.verdict(prim, s)
    assert why is None, why
    return lat, s, lat.plan_for(Sample("rotate", prim_name, s, True, None))


@pytest.mark.parametrize(("case", "chain"), [(CW_RIGHT_CHAIN, "right"),
                                             (CCW_LEFT_CHAIN, "left")])
def test_the_start_chain_is_read_from_the_angles(case, chain):
    lat, s, plan = _case(case)
    fixed = FIXED_LEFT if chain == "left" else FIXED_RIGHT
    other = FIXED_RIGHT if chain == "left" else FIXED_LEFT
    assert lat.problem.angles(s, fixed) is not None
    if chain == "right":
        assert lat.problem.angles(s, other) is None  # the plan takes the left when it can
    assert plan.start.flat_on == chain  # the planner records the chain it solved
    assert snapshot_chain(lat.obj, plan.start, lat.hand) == chain
    older = plan.start.model_copy(update={"flat_on": None})  # a plan made before it was
    assert snapshot_chain(lat.obj, older, lat.hand) == chain  # recorded: solved again


@pytest.mark.parametrize("case", [CW_RIGHT_CHAIN, CCW_LEFT_CHAIN], ids=["cw", "ccw-mirror"])
def test_a_roll_from_either_chain_lands(case):
    _, _, plan = _case(case)
    res = run_trial(plan, arm="panda", seed=0)
    out = classify(res, plan.to_json(), Tolerances())
    assert out["twin"] == "success", out
    assert out["errors"]["d_mm"] < 3.0 and out["errors"]["deg"] < 5.0, out
