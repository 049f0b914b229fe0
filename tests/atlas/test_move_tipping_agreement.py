"""`move_tipping` agrees with the twin: moves whose low-pad wedge (fingers off parallel)
pushes the object over its base edge topple it or land it off target in the twin, and the
constraint refuses them; moves well inside the limit on the same objects land, and it keeps
them. The samples come from the atlas (`tools/feasibility_atlas.py --budget 40`, seeds 0 and
1 and the reference model's seed 0, 2026-12-22): below a tip ratio of 1 all 151
model-feasible moves succeeded, above 1.6, 2 of 36 moves."""

from __future__ import annotations

import numpy as np
import pytest

from tests.atlas.agreement import sample, twin_agrees
from vftwin.atlas.sampling import Lattice
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.plugins_builtin.physics import tip_ratio

CASES = [  # object, primitive, left face, distal, d_left, d_right, z, refused
    ("rectangular_prism_curved", "move_down", "4", (0, -1, 0), 0.045, 0.085, 0.025, True),
    ("square_prism", "move_up", "2", (0, 1, 0), 0.03, 0.03, 0.02, True),
    ("rectangular_prism_curved", "move_up", "2", (0, 1, 0), 0.07, 0.09, 0.015, False),
    ("square_prism", "move_down", "4", (0, -1, 0), 0.09, 0.1, 0.02, False),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{'refused' if c[7] else 'kept'}")
def test_the_constraint_refuses_the_moves_that_tip_in_the_twin(case):
    name, prim_name, left, distal, dl, dr, z, refused = case
    lat, s, why = sample(name, prim_name, left, distal, dl, dr, z)
    p = lat.problem
    ratio = tip_ratio(p, s)[0]
    if refused:
        assert why and why.startswith("constraint move_tipping"), why
        assert ratio > 1.5
    else:
        assert why is None and ratio < 0.6
    twin_agrees(lat, prim_name, s, why, refused)


def test_the_tip_ratio_is_the_wedge_moment_over_gravity():
    """By hand for the curved prism (30 x 20 x 80 mm) standing on its end, grasped on its
    20 mm faces with the fingers 11 deg apart: contact 65 mm up, base edge 10 mm from the
    centre of mass, move grip 2 x the weight (0.2 / (2 x 0.05))."""
    lat = Lattice(Catalog().load("rectangular_prism_curved"), load_hand("reference"))
    p = lat.problem
    s = GraspState(p.space.grasp_id("4", np.array([0.0, -1.0, 0.0])), 0.045, 0.085, 0.025)
    a = p.angles(s)
    ratio, toward = tip_ratio(p, s)
    want = 2 * 2.0 * np.sin(abs(a[0] - a[1]) / 2) * 0.065 / 0.010
    assert toward == 1 and ratio == pytest.approx(want, rel=1e-6)
    assert ratio > 2
    # the reference model switches it off
    ref = Lattice(Catalog().load("rectangular_prism_curved"), load_hand("reference"),
                  model="reference")
    prim = next(x for x in ref.primitives if x.name == "move_down")
    assert ref.verdict(prim, s)[1] is None
