"""`slide_finger_skew` agrees with the twin: slides from grasps whose fingers are far from
parallel (across the prisms' length) slide out in the twin, and the
constraint refuses them; near-parallel slides on the same objects succeed, and it keeps
them. The four samples come from the atlas (`tools/feasibility_atlas.py --budget 40 --seed
0`, 2026-12-22), where every model-feasible slide with the fingers more than 20.7 deg from
parallel failed (12 of 12; of those the constraint refuses on seed 1, 7 of 8)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.atlas.agreement import sample, twin_agrees

CASES = [  # object, primitive, left face, distal, d_left, d_right, z, refused
    ("square_prism", "slide_left_up", "5", (0, -1, 0), 0.115, 0.1, 0.01, True),
    ("rectangular_prism_curved", "slide_left_up", "5", (0, 1, 0), 0.075, 0.08, 0.01, True),
    ("square_prism", "slide_left_up", "1", (-1, 0, 0), 0.085, 0.115, 0.035, False),
    ("rectangular_prism_curved", "slide_right_down", "3", (1, 0, 0), 0.075, 0.06, 0.03, False),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{'refused' if c[7] else 'kept'}")
def test_the_constraint_refuses_the_slides_the_twin_loses(case):
    name, prim_name, left, distal, dl, dr, z, refused = case
    lat, s, why = sample(name, prim_name, left, distal, dl, dr, z)
    p = lat.problem
    skew = math.degrees(abs(np.subtract(*p.angles(s))))
    if refused:
        assert why and why.startswith("constraint slide_finger_skew"), why
        assert skew > math.degrees(p.hand.slide_max_skew)
    else:
        assert why is None and skew < 10
    out = twin_agrees(lat, prim_name, s, why, refused)
    assert not refused or out["kind"] in ("slid_out", "drop"), out
