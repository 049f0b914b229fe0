"""`slide_wedge` agrees with the twin (issue 28). In a slide the high pad holds the object and
the low pad only squeezes it, through the nearest point of its face: its proximal corner when
the fingers open toward their tips. That push acts along the low pad's normal, so across the
object's width w it lands w tan(delta) further toward the opening; the high pad's reaction
cannot lie outside its contact. The object is `r008_rounded_prism` of the seed-101 random
atlas (38.7 x 21.8 x 52.3 mm, held across its 52.3 mm length, fingers 16.5 deg apart), whose
refused sample lost the left pad: the push landed 5.5 mm past the contact's end at the
fingertip. Atlas, both random rounds: 0 of 64 slides whose push missed the contact landed
(docs/model.md)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.atlas.agreement import twin_agrees
from vftwin.atlas.sampling import Lattice
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.objects import object_from_spec
from vftwin.planner import bench_objects as bo
from vftwin.plugins_builtin.physics import wedge_clearance

CASES = [  # primitive, left face, distal, d_left, d_right, z, clearance (mm), refused
    ("slide_right_up", "6", (-1, 0, 0), 0.12, 0.095, 0.01, -5.5, True),
    ("slide_right_up", "6", (1, 0, 0), 0.07, 0.0623, 0.005, None, False),
]


@pytest.fixture(scope="module")
def lattice() -> Lattice:
    spec = bo.box_spec("rounded_39x22x52", 0.0387, 0.0218, 0.0523, round_edges=0.003)
    return Lattice(object_from_spec(spec), load_hand("reference"))


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{'refused' if c[7] else 'kept'}")
def test_the_constraint_refuses_the_slides_whose_squeeze_misses_the_high_pad(lattice, case):
    prim_name, left, distal, dl, dr, z, clearance, refused = case
    p = lattice.problem
    s = GraspState(p.space.grasp_id(left, np.array(distal, dtype=float)), dl, dr, z)
    # a slide along the right finger keeps the object on the left (high) pad
    m = wedge_clearance(p, s, "left")
    assert m is not None
    if clearance is not None:
        assert m * 1e3 == pytest.approx(clearance, abs=0.2)
    prim = next(x for x in lattice.primitives if x.name == prim_name)
    why = lattice.verdict(prim, s)[1]
    if refused:
        assert m < 0
        assert why is not None and why.startswith("constraint slide_wedge"), why
        assert "beyond the left pad's contact" in why and "open toward their tips" in why
    else:
        assert m > 0 and why is None, why
    twin_agrees(lattice, prim_name, s, why, refused)


def test_the_clearance_uses_the_faces_real_edges(lattice):
    """Moving the high pad's contact toward the palm (d_left smaller) leaves more of the face
    on the pad beyond where the push lands: the clearance grows by the same amount."""
    p = lattice.problem
    gid = p.space.grasp_id("6", np.array([-1.0, 0.0, 0.0]))
    a = wedge_clearance(p, GraspState(gid, 0.12, 0.095, 0.01), "left")
    b = wedge_clearance(p, GraspState(gid, 0.115, 0.095, 0.01), "left")
    assert a is not None and b is not None and b > a
