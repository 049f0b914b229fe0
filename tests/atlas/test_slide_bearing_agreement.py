"""`slide_bearing` agrees with the twin (issue 28). Fingers 0.1 rad or more from parallel in a
slide do not lie flat on the object: the low pad bears on its face's nearest edge. Across a
hexagonal prism's end caps that is a corner of the hexagon, and the object turns on the pad
(the twin: 88 deg, landing 18 mm low); across its side faces it is a full edge and the slide
lands. The prism is `r001_regular_prism` of the seed-101 random atlas at 1ca8e19 (side
17.2 mm, 52.3 mm long, 40 g). Atlas, all random rounds: model-feasible slides bearing on a
corner or an edge under 7.5 mm, 7 of 46 landed (docs/model.md)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.atlas.agreement import twin_agrees
from vftwin.atlas.sampling import Lattice
from vftwin.authoring.build import author, regular_prism_shape
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.objects import object_from_spec
from vftwin.plugins_builtin.physics import bearing_length

CASES = [  # primitive, left face, distal, d_left, d_right, z, bearing (m), refused
    ("slide_right_down", "7", (-1.0, 0.0, 0.0), 0.06, 0.065, 0.01, 0.0, True),
    ("slide_right_up", "3", (-0.5, 0.866025404, 0.0), 0.07, 0.045, 0.005, 0.03, False),
]


@pytest.fixture(scope="module")
def lattice() -> Lattice:
    spec = author("hex_17x52", regular_prism_shape(6, 0.017205038021850846, 0.0523, None)).spec
    return Lattice(object_from_spec(spec), load_hand("reference"))


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{'refused' if c[7] else 'kept'}")
def test_the_constraint_refuses_the_slides_that_bear_on_a_corner(lattice, case):
    prim_name, left, distal, dl, dr, z, bearing, refused = case
    p = lattice.problem
    s = GraspState(p.space.grasp_id(left, np.array(distal, dtype=float)), dl, dr, z)
    # a slide along the right finger keeps the object on the left (high) pad
    got = bearing_length(p, s, "left")
    assert got is not None and got == pytest.approx(bearing, abs=1e-3)
    prim = next(x for x in lattice.primitives if x.name == prim_name)
    why = lattice.verdict(prim, s)[1]
    if refused:
        assert why is not None and why.startswith("constraint slide_bearing"), why
        assert "bears on a corner of its face" in why
    else:
        assert why is None, why
    twin_agrees(lattice, prim_name, s, why, refused)


def test_fingers_near_parallel_are_not_judged(lattice):
    """Below slide_bearing_skew the soft pad lies flat on the face: no bearing is judged."""
    import dataclasses

    from vftwin.planner.problem import build_problem

    base = lattice.problem
    loose = dataclasses.replace(base.hand, slide_bearing_skew=3.0)
    p = build_problem(base.obj, base.task, loose)
    s = GraspState(p.space.grasp_id("7", np.array([-1.0, 0.0, 0.0])), 0.06, 0.065, 0.01)
    assert bearing_length(p, s, "left") is None
