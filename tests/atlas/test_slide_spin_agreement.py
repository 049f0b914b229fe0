"""`slide_spin` agrees with the twin (issue 28). In a slide the low pad carries nothing: the
high pad alone holds the object against its weight, which acts along the hand normal, in the
pad's plane, at the centre of mass. Where that lies along the finger from the contact's centre
(the pad near one end of an 86 mm box held along its length), gravity turns the object about
the pad's normal; beyond the pad's torsional friction it turns on the pad and lands low. The
box is `r000_box` of the seed-101 random atlas (25.8 x 38.5 x 86 mm, 85 g), where the refused
sample turned 13 deg and landed 9 mm low."""

from __future__ import annotations

import numpy as np
import pytest

from tests.atlas.agreement import twin_agrees
from vftwin.atlas.sampling import Lattice
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.objects import object_from_spec
from vftwin.planner import bench_objects as bo
from vftwin.plugins_builtin.physics import spin_ratio

CASES = [  # primitive, left face, distal, d_left, d_right, z, spin ratio, refused
    ("slide_right_up", "3", (0, 0, 1), 0.115, 0.0955, 0.01, 0.99, True),
    ("slide_right_down", "3", (0, 0, -1), 0.0895, 0.0805, 0.01, 0.39, False),
]


@pytest.fixture(scope="module")
def box_lattice() -> Lattice:
    spec = bo.box_spec("box_26x38x86", 0.0258, 0.0385, 0.086)
    return Lattice(object_from_spec(spec), load_hand("reference"))


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{'refused' if c[7] else 'kept'}")
def test_the_constraint_refuses_the_slides_whose_object_turns_on_its_high_pad(box_lattice, case):
    prim_name, left, distal, dl, dr, z, ratio, refused = case
    lat = box_lattice
    p = lat.problem
    s = GraspState(p.space.grasp_id(left, np.array(distal, dtype=float)), dl, dr, z)
    # a slide along the right finger keeps the object on the left (high) pad
    assert spin_ratio(p, s, "left") == pytest.approx(ratio, abs=0.01)
    prim = next(x for x in lat.primitives if x.name == prim_name)
    why = lat.verdict(prim, s)[1]
    if refused:
        assert why is not None and why.startswith("constraint slide_spin"), why
        assert "the left pad alone holds the object" in why
    else:
        assert why is None
    twin_agrees(lat, prim_name, s, why, refused)


def test_the_reference_model_and_a_looser_hand_allow_the_slide(box_lattice):
    """The paper's model switches the constraint off; a hand whose slides squeeze harder
    (slide_grip_force) holds the same slide."""
    import dataclasses

    from vftwin.planner.problem import build_problem

    base = box_lattice.problem
    s = GraspState(base.space.grasp_id("3", np.array([0.0, 0.0, 1.0])), 0.115, 0.0955, 0.01)
    child = GraspState(s.grasp, s.d_left, 0.1005, s.z)
    con = next(c for c in base.constraints if c.name == "slide_spin")
    assert con.check(base, s, "slide_right_up", child, None) is not None
    ref = build_problem(base.obj, base.task, base.hand, model="reference")
    assert all(c.name != "slide_spin" for c in ref.constraints)
    strong = dataclasses.replace(base.hand, slide_grip_force=6.0)
    p = build_problem(base.obj, base.task, strong)
    con = next(c for c in p.constraints if c.name == "slide_spin")
    gid = p.space.grasp_id("3", np.array([0.0, 0.0, 1.0]))
    assert con.check(p, GraspState(gid, 0.115, 0.0955, 0.01), "slide_right_up",
                     GraspState(gid, 0.115, 0.1005, 0.01), None) is None
