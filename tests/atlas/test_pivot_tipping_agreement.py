"""`pivot_tipping` agrees with the twin (issue 28). In a pivot's second stage both pads are low
and slide along the arc while the object stands on its table face: their drag (the move
grip's friction, move_grip_fraction x m g) pushes it at the contact's height, and gravity holds
it with m g b about the footprint's nearest edge. A hexagonal prism standing on its 21 mm end
(side 10.67 mm, 85.4 mm tall, 25 g: the shape of `r009_scanned` of the seed-303 random atlas)
held 35 mm above its middle is dragged out toward the fingertips (the twin: lost the left pad,
the object 30 mm out); the 19 x 25 mm box (`r015_box` of seed 101) held 30 mm up pivots and
lands. Random atlas under the fixed pivot executor (seeds 101/202/303, the margin off so the
tipping side is sampled too), model-feasible pivots: at most 1.35 x gravity's moment 67 of 69
landed, above it 6 of 15 (docs/model.md)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.atlas.agreement import twin_agrees
from vftwin.atlas.sampling import Lattice
from vftwin.authoring.build import author, box_shape, regular_prism_shape
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.objects import object_from_spec
from vftwin.plugins_builtin.physics import pivot_tip_ratio

HEXAGON = ("hexagon", 0.01067, 0.0854, 0.025)  # side, height (m), mass (kg)
# the seed-101 atlas's `r010_box` (w, d, h; mass from the default density): its pivots between
# 1.44 and 1.58 land or drop by the grasp (1.52 held 30 mm up lands, 1.46 and 1.58 drop), the
# band where the margin lies; the hexagon above is lost at each grasp tried
TALL_BOX = ((0.0171, 0.0164, 0.0729), None)
CASES = [  # object, left face, distal, d_left, d_right, z, ratio, refused
    (HEXAGON, "1", (1.0, 0.0, 0.0), 0.095, 0.07, 0.035, 1.60, True),
    (((0.0192, 0.0253, 0.0632), None), "3", (1.0, 0.0, 0.0), 0.085, 0.1, 0.03, 1.14, False),
]


def _lattice(what: tuple) -> Lattice:
    if what[0] == "hexagon":
        _, side, height, mass = what
        spec = author("hexagon", regular_prism_shape(6, side, height, None), mass=mass).spec
    else:
        spec = author("box", box_shape(*what[0], None)).spec
    return Lattice(object_from_spec(spec), load_hand("reference"))


def _verdict(case):
    size, left, distal, dl, dr, z, ratio, refused = case
    lat = _lattice(size)
    p = lat.problem
    s = GraspState(p.space.grasp_id(left, np.array(distal, dtype=float)), dl, dr, z)
    if ratio is not None:
        assert pivot_tip_ratio(p, s) == pytest.approx(ratio, abs=0.01)
    prim = next(x for x in lat.primitives if x.name == "pivot")
    return lat, s, lat.verdict(prim, s)[1]


@pytest.mark.parametrize("case", CASES, ids=["refused", "kept"])
def test_the_constraint_refuses_the_pivots_that_drag_a_tall_object_over(case):
    lat, s, why = _verdict(case)
    if case[-1]:
        assert why is not None and why.startswith("constraint pivot_tipping"), why
        assert "x gravity's moment about the object's nearest base edge" in why
    else:
        assert why is None, why
    twin_agrees(lat, "pivot", s, why, case[-1])


def test_the_twin_loses_the_pivots_the_constraint_refuses():
    """Two more hexagon grasps above the margin (1.55 and 1.60: lower, and the fingers the
    other way round) are lost as well."""
    for dl, dr, z in ((0.095, 0.07, 0.03), (0.07, 0.1, 0.035)):
        case = (HEXAGON, "1", (1.0, 0.0, 0.0), dl, dr, z, None, True)
        lat, s, why = _verdict(case)
        assert why is not None and why.startswith("constraint pivot_tipping"), why
        twin_agrees(lat, "pivot", s, why, True)


def test_the_drag_grows_with_the_contact_height_and_not_with_the_mass():
    """h / b: the contact's height over the base's half-width; the mass cancels (the move
    grip is a share of the weight)."""
    import dataclasses

    lat = _lattice(TALL_BOX)
    p = lat.problem
    g = p.space.grasp_id("1", np.array([1.0, 0.0, 0.0]))
    low, high = (pivot_tip_ratio(p, GraspState(g, 0.095, 0.065, z)) for z in (0.0, 0.03))
    assert low < high
    heavy = dataclasses.replace(p.obj, mass=p.obj.mass * 5)
    from vftwin.planner.problem import build_problem

    q = build_problem(heavy, p.task, p.hand)
    assert pivot_tip_ratio(q, GraspState(g, 0.095, 0.065, 0.03)) == pytest.approx(high)
