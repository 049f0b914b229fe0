"""A rotation rolls onto a neighbouring face, never onto the opposite one. A grasp turned in
its face's plane (measured after the object turned on a pad) has no neighbour along the hand
normal, and the opposite face was taken for one: a half-turn "rotation" swapping the faces,
which the plan schema refuses (a closed-loop trial of rectangular_prism_curved/3 ended in an
error: "rotation.angle ... got -3.141593")."""

from __future__ import annotations

import math

import pytest

from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspSpace
from vftwin.model.hand import load_hand


@pytest.mark.parametrize("name", ["rectangular_prism_curved", "square_prism",
                                  "hexagonal_prism_tall"])
def test_a_grasp_turned_in_its_face_plane_has_no_half_turn(name: str) -> None:
    obj = Catalog([]).load(name)
    sp = GraspSpace(obj, load_hand())
    fid, face = next(iter(obj.faces.items()))
    for tilt in (0.0, 3.0, 5.0, 20.0):
        t = math.radians(tilt)
        distal = math.cos(t) * face.u_axis + math.sin(t) * face.v_axis
        g = sp.grasp_id(fid, distal)
        for ccw in (True, False):
            r = sp.rotation(g, ccw)
            if r is None:
                continue
            assert r.angle < math.pi - 1e-6
            assert sp.grasps[r.grasp].left_face != sp.grasps[g].right_face
            if tilt == 0.0:  # on the axes: the belt's neighbour, by its exterior angle
                assert r.angle <= math.radians(90.0) + 1e-9
