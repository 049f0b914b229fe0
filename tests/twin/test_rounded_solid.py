"""The twin simulates the solid `vftwin objects new --round-edges` authors: the prism's long (z)
edges rounded. It used to round only boxes, and a box's longest axis, so a rounded hexagonal
prism was simulated sharp and a box lying along x had its x edges rounded instead of its z
edges."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from vftwin.authoring import build
from vftwin.authoring.meshing import mass_properties
from vftwin.model.catalog import Catalog
from vftwin.twin.shapes import object_shape


def _volumes(shape: build.Shape) -> tuple[float, float, float]:
    """(the twin's solid, the authored mesh, the sharp prism of the planning faces), m^3."""
    obj = build.author("x", shape).model
    twin = trimesh.convex.convex_hull(object_shape(obj).true_vertices).volume
    sharp = trimesh.convex.convex_hull(obj.vertices).volume
    return float(twin), mass_properties(shape.mesh, None, 1000.0).volume, float(sharp)


@pytest.mark.parametrize("shape", [
    build.regular_prism_shape(6, 0.02, 0.07, 0.003),
    build.regular_prism_shape(8, 0.015, 0.05, 0.004),
    build.cross_section_shape("0,0 0.04,0 0.05,0.02 0.01,0.03", 0.06, 0.003),
    build.box_shape(0.08, 0.03, 0.02, 0.004),  # longest along x, rounded along z
], ids=["hexagon", "octagon", "irregular", "box along x"])
def test_the_twins_solid_is_the_authored_rounded_prism(shape: build.Shape) -> None:
    twin, mesh, sharp = _volumes(shape)
    assert twin == pytest.approx(mesh, rel=2e-3)  # 6 arc segments a quarter turn against 8
    assert sharp - twin > 0.5 * (sharp - mesh)  # the rounding is there, not the sharp prism


def test_the_rounding_follows_z_whatever_axis_is_longest() -> None:
    obj = build.author("x", build.box_shape(0.08, 0.03, 0.02, 0.004)).model
    v = object_shape(obj).true_vertices
    corner = np.array([0.04, 0.015])
    assert np.hypot(*(np.abs(v[:, :2]) - corner).T).min() > 1e-3  # the z edges are round
    assert np.isclose(np.abs(v[:, 2]), 0.01).all()  # and the ends along z stay flat


def test_the_curved_prism_keeps_its_measured_solid() -> None:
    """Built from its extents, point for point as before (every number measured on it)."""
    obj = Catalog([]).load("rectangular_prism_curved")
    v = object_shape(obj).true_vertices
    assert v.shape == (56, 3)  # 28 points around, at both ends
    assert np.allclose(np.ptp(v, axis=0), [0.03, 0.02, 0.08])
    assert np.isclose(np.abs(v[:, 2]), 0.04).all()
    r = 0.004
    inner = np.clip(np.abs(v[:, :2]) - [0.015 - r, 0.01 - r], 0.0, None)
    on_arc = (inner > 1e-12).all(axis=1)
    assert np.allclose(np.hypot(*inner[on_arc].T), r)
