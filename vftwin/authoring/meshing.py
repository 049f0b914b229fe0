"""Watertight triangle meshes of convex solids: construction, OBJ text and mass properties."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vftwin.authoring.polytope import PlanarFace
from vftwin.errors import InputError


@dataclass(frozen=True, eq=False)
class TriMesh:
    """Vertices (n, 3) in metres and triangles (m, 3), counter-clockwise seen from outside."""

    vertices: np.ndarray
    triangles: np.ndarray

    def translated(self, offset: np.ndarray) -> TriMesh:
        return TriMesh(self.vertices + offset, self.triangles)


@dataclass(frozen=True)
class MassProperties:
    volume: float  # m^3
    mass: float  # kg
    center_of_mass: tuple[float, float, float]  # m, object frame
    inertia: tuple[tuple[float, float, float], ...]  # kg m^2, about the centre of mass


def _vertex_index(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weld equal points (to 1e-9 m) into unique vertices: (unique, index per point)."""
    keys = np.round(points, 9) + 0.0
    uniq, inv = np.unique(keys, axis=0, return_inverse=True)
    return uniq, inv.reshape(-1)


def faces_to_mesh(faces: Sequence[PlanarFace]) -> TriMesh:
    """Fan-triangulate convex planar faces that share their vertices."""
    pts = np.vstack([f.vertices for f in faces])
    uniq, inv = _vertex_index(pts)
    tris = []
    start = 0
    for f in faces:
        idx = inv[start : start + len(f.vertices)]
        start += len(f.vertices)
        for i in range(1, len(idx) - 1):
            tris.append([idx[0], idx[i], idx[i + 1]])
    return TriMesh(uniq, np.array(tris, dtype=np.int64))


def extrude_ring(ring: np.ndarray, height: float) -> TriMesh:
    """Mesh of a prism over a convex counter-clockwise ring; caps fanned from their centre."""
    n = len(ring)
    z0, z1 = -height / 2, height / 2
    c = ring.mean(axis=0)
    verts = np.vstack(
        [
            np.column_stack([ring, np.full(n, z0)]),
            np.column_stack([ring, np.full(n, z1)]),
            [[c[0], c[1], z0], [c[0], c[1], z1]],
        ]
    )
    cb, ct = 2 * n, 2 * n + 1
    tris = []
    for i in range(n):
        j = (i + 1) % n
        tris += [[i, j, n + j], [i, n + j, n + i], [ct, n + i, n + j], [cb, j, i]]
    return TriMesh(verts, np.array(tris, dtype=np.int64))


def _trimesh(mesh: TriMesh):  # noqa: ANN202 - trimesh is imported lazily
    import trimesh

    return trimesh.Trimesh(mesh.vertices, mesh.triangles, process=False)


def check_watertight_convex(mesh: TriMesh) -> None:
    tm = _trimesh(mesh)
    if not (tm.is_watertight and tm.is_winding_consistent and tm.volume > 0):
        raise InputError("internal: the generated mesh is not a closed outward surface")
    if not tm.is_convex:
        raise InputError("internal: the generated mesh is not convex")


def mass_properties(mesh: TriMesh, mass: float | None, density: float | None) -> MassProperties:
    """Uniform-density mass properties: give `mass` (kg) or `density` (kg/m^3)."""
    tm = _trimesh(mesh)
    volume = float(tm.volume)
    if volume <= 0:
        raise InputError("the mesh encloses no volume")
    if mass is None:
        if density is None or density <= 0:
            raise InputError("give a positive --mass or --density")
        mass = density * volume
    elif mass <= 0:
        raise InputError(f"--mass must be positive, got {mass}")
    tm.density = mass / volume
    inertia = np.asarray(tm.moment_inertia, dtype=float)  # about the centre of mass
    return MassProperties(
        volume=volume,
        mass=float(mass),
        center_of_mass=tuple(float(x) for x in tm.center_mass),  # type: ignore[arg-type]
        inertia=tuple(tuple(float(x) for x in row) for row in inertia),  # type: ignore[arg-type]
    )


def _num(x: float) -> str:
    s = f"{x:.9f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def obj_text(mesh: TriMesh, name: str) -> str:
    """Wavefront OBJ text, deterministic: the same mesh always gives the same bytes."""
    lines = [
        f"# vftwin: watertight convex mesh of {name}, object frame, metres",
        f"o {name}",
    ]
    lines += [f"v {_num(x)} {_num(y)} {_num(z)}" for x, y, z in mesh.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in mesh.triangles]
    return "\n".join(lines) + "\n"
