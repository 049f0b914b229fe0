"""Prisms, boxes, rounded edges: planning faces, numbering and meshes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vftwin.authoring import build
from vftwin.authoring.meshing import check_watertight_convex, mass_properties
from vftwin.errors import InputError


def test_box_faces_follow_the_paper_numbering() -> None:
    a = build.author("b", build.box_shape(0.03, 0.02, 0.08, None))
    normals = {fid: tuple(np.round(f.normal, 9)) for fid, f in a.model.faces.items()}
    assert normals == {
        "1": (0, -1, 0),
        "2": (1, 0, 0),
        "3": (0, 1, 0),
        "4": (-1, 0, 0),
        "5": (0, 0, 1),
        "6": (0, 0, -1),
    }
    f1 = a.model.faces["1"]  # side faces: u along the ring, v = +z
    assert np.allclose(f1.u_axis, [1, 0, 0]) and np.allclose(f1.v_axis, [0, 0, 1])
    assert a.spec["mass"] == pytest.approx(0.048)  # default density 1000 kg/m^3
    assert sorted(a.model.parallel_pairs()) == [("1", "3"), ("2", "4"), ("5", "6")]


def test_regular_prism_has_a_side_facing_minus_y() -> None:
    a = build.author("h", build.regular_prism_shape(6, 0.02, 0.03, None), mass=0.03)
    assert len(a.model.faces) == 8
    assert np.allclose(a.model.faces["1"].normal, [0, -1, 0])
    assert np.allclose(a.model.faces["2"].normal, [math.sqrt(3) / 2, -0.5, 0])
    assert np.allclose(a.model.faces["7"].normal, [0, 0, 1])
    assert a.spec["mass"] == 0.03
    assert len(a.model.parallel_pairs()) == 4


def test_prism_accepts_either_orientation_and_recentres() -> None:
    ccw = build.cross_section_shape("0,0 0.04,0 0.04,0.02 0,0.02", 0.05, None)
    cw = build.cross_section_shape("0,0 0,0.02 0.04,0.02 0.04,0", 0.05, None)
    a, b = build.author("p", ccw), build.author("q", cw)
    for x in (a, b):
        assert np.allclose(x.model.centroid, 0, atol=1e-9)
        assert np.allclose(x.spec["center_of_mass"], 0, atol=1e-7)
    assert a.spec["faces"] == b.spec["faces"]


@pytest.mark.parametrize(
    "points, why",
    [
        ("0,0 0.04,0 0.02,0.01 0.02,0.04", "not convex"),
        ("0,0 0.02,0 0.04,0 0.02,0.03", "collinear"),
        ("0,0 0.04,0", "at least 3"),
        ("0,0 0.04,0 0.04,0.04 0,0.04 0.02,0.02", "not convex"),
        ("0,0 40,0 20,30", "metres"),
        ("0,0 x,0 1,1", "not a pair of numbers"),
    ],
)
def test_bad_cross_sections_say_why(points: str, why: str) -> None:
    with pytest.raises(InputError, match=why):
        build.cross_section_shape(points, 0.03, None)


def test_rounded_box_keeps_sharp_planning_faces_and_a_rounded_mesh() -> None:
    r = 0.004
    shape = build.box_shape(0.03, 0.02, 0.08, r)
    check_watertight_convex(shape.mesh)
    props = mass_properties(shape.mesh, None, 1000.0)
    exact = (0.03 * 0.02 - (4 - math.pi) * r * r) * 0.08
    assert props.volume == pytest.approx(exact, rel=2e-3)  # arcs are 8 segments per corner
    a = build.author("c", shape)
    assert a.spec["shape"]["round_edges"] == r
    assert np.allclose(np.ptp(a.model.vertices, axis=0), [0.03, 0.02, 0.08])


def test_too_large_radius_is_rejected() -> None:
    with pytest.raises(InputError, match="flat face"):
        build.box_shape(0.03, 0.02, 0.08, 0.011)


def test_inertia_of_a_box() -> None:
    a = build.author("b", build.box_shape(0.03, 0.02, 0.08, None), mass=0.1)
    ixx = 0.1 * (0.02**2 + 0.08**2) / 12
    izz = 0.1 * (0.03**2 + 0.02**2) / 12
    inertia = np.array(a.spec["inertia"])
    assert inertia[0, 0] == pytest.approx(ixx, rel=1e-5)
    assert inertia[2, 2] == pytest.approx(izz, rel=1e-5)
    assert abs(inertia[0, 1]) < 1e-12
