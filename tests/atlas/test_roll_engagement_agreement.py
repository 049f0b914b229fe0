"""`roll_engagement` agrees with the twin: rotations with half the pad or less on the object
(the pad's centre at the object's top edge) twist the object out of the hand plane in the
twin, and the constraint refuses them; the same rotations with the pads lower on the object
land flat, and it keeps them. Samples: the atlas (`tools/feasibility_atlas.py --budget 40`,
seeds 0 and 1, 2026-12-22): with half the pad on the object a median twist of 4.6 deg and 6
of 27 failures, with more 1.0 deg and 3 of 213."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.atlas.agreement import in_twin, sample
from vftwin.plugins_builtin.physics import pad_band

CURVED = "rectangular_prism_curved"
CASES = [  # primitive, d_left, d_right, z, refused (left face 1, distal -x)
    ("rotate_cw", 0.095, 0.075, 0.04, True),
    ("rotate_ccw", 0.09, 0.1, 0.04, True),
    ("rotate_cw", 0.095, 0.075, 0.03, False),
    ("rotate_ccw", 0.09, 0.1, 0.02, False),
]


def _twist_deg(res: dict) -> float:
    """How far the object's axis that lay along the hand normal turned out of it."""
    R0 = np.array(res["start"]["measured"]["object_in_hand"]["R"])
    R1 = np.array(res["steps"][0]["measured"]["object_in_hand"]["R"])
    n = R1 @ (R0.T @ np.array([0.0, 0.0, 1.0]))
    return math.degrees(math.acos(float(np.clip(n[2], -1.0, 1.0))))


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-z{c[3]}")
def test_the_constraint_refuses_the_rolls_that_twist_in_the_twin(case):
    prim_name, dl, dr, z, refused = case
    lat, s, why = sample(CURVED, prim_name, "1", (-1.0, 0.0, 0.0), dl, dr, z)
    p = lat.problem
    band = pad_band(p, s)
    if refused:
        assert why and why.startswith("constraint roll_engagement"), why
        assert band == pytest.approx(p.hand.pad_height / 2)
    else:
        assert why is None and band > 0.6 * p.hand.pad_height
    res, out = in_twin(lat, prim_name, s, why)
    if refused:
        assert out["twin"] == "failure" and _twist_deg(res) > 6.0, (out, _twist_deg(res))
    else:
        assert out["twin"] == "success" and _twist_deg(res) < 4.0, (out, _twist_deg(res))
