"""Convex hulls of meshes and point clouds: coplanar facets merged into faces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.authoring.conftest import box_cloud
from vftwin.authoring import build
from vftwin.authoring.hull import hull_faces
from vftwin.authoring.meshing import obj_text
from vftwin.errors import InputError


@pytest.mark.parametrize("seed", range(5))
def test_noisy_box_cloud_gives_six_faces(seed: int) -> None:
    size = (0.03, 0.02, 0.08)
    faces = hull_faces(box_cloud(size, 3000, 0.0002, seed))
    assert len(faces) == 6
    a = build.author("scan", build.Shape(faces, build.faces_to_mesh(faces), {"kind": "mesh"}))
    assert len(a.model.parallel_pairs()) == 3
    for fa, fb in a.model.parallel_pairs():
        f, g = a.model.faces[fa], a.model.faces[fb]
        width = float((f.centroid - g.centroid) @ f.normal)
        axis = int(np.argmax(np.abs(f.normal)))
        assert abs(width - size[axis]) < 0.3e-3  # 0.3 mm for 0.2 mm noise


def test_triangulated_hexagon_mesh_gives_its_eight_faces(tmp_path: Path) -> None:
    shape = build.regular_prism_shape(6, 0.02, 0.05, None)
    f = tmp_path / "hex.obj"
    f.write_text(obj_text(shape.mesh, "hex"))
    a = build.author("hex", build.mesh_shape(f))
    ref = build.author("ref", shape)
    assert list(a.spec["faces"]) == list(ref.spec["faces"])
    for fid, face in ref.spec["faces"].items():  # same numbering and vertex order
        got = a.spec["faces"][fid]
        assert np.allclose(got["normal"], face["normal"], atol=1e-7)
        assert np.allclose(got["vertices"], face["vertices"], atol=2e-7)


def test_stl_in_millimetres_needs_scale(tmp_path: Path) -> None:
    import open3d as o3d

    m = o3d.geometry.TriangleMesh.create_box(30.0, 20.0, 10.0)
    m.compute_triangle_normals()
    f = tmp_path / "box.stl"
    o3d.io.write_triangle_mesh(str(f), m)
    with pytest.raises(InputError, match="--scale 0.001"):
        build.mesh_shape(f)
    a = build.author("box", build.mesh_shape(f, scale=0.001))
    assert len(a.model.faces) == 6
    assert np.allclose(np.ptp(a.model.vertices, axis=0), [0.03, 0.02, 0.01])


@pytest.mark.parametrize(
    "points",
    [
        np.array([[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0], [0.01, 0.01, 0], [0.005, 0.002, 0]]),
        np.array([[0, 0, 0], [0.01, 0, 0], [0.02, 0, 0], [0.03, 0, 0]]),
        np.array([[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0]]),
    ],
)
def test_degenerate_point_sets_are_rejected(points: np.ndarray) -> None:
    with pytest.raises(InputError, match="degenerate mesh"):
        hull_faces(points.astype(float))


def test_tetrahedron_has_no_grasp_pair() -> None:
    pts = np.array([[0, 0, 0], [0.03, 0, 0], [0, 0.03, 0], [0, 0, 0.03]], dtype=float)
    faces = hull_faces(pts)
    with pytest.raises(InputError, match="no pair of parallel faces"):
        build.author("tet", build.Shape(faces, build.faces_to_mesh(faces), {"kind": "mesh"}))
