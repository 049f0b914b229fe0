"""The object's collision shape and true inertia, from the catalog's faces.

PyBullet wraps a convex mesh in a +1 mm collision margin and gives it bounding-box inertia
(TWIN.md). We shrink the hull by the margin (each face plane moved inward, vertices re-solved
from their incident planes) so the margin grows it back to the true size, and set the inertia
of the true solid (trimesh). Axis-aligned boxes without rounded edges use GEOM_BOX, whose margin
lies inside its extents and which is the more robust shape.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from shapely.geometry import MultiPoint, Polygon, box

from vftwin.model.objects import ObjectModel
from vftwin.twin.grasp_frames import quat_from_matrix

MESH_MARGIN = 0.001  # m: Bullet's default convex-hull collision margin


@dataclass(frozen=True)
class ObjectShape:
    kind: str  # "box" | "mesh"
    half_extents: tuple[float, float, float] | None
    vertices: np.ndarray | None  # (n, 3) shrunk hull vertices, object frame
    true_vertices: np.ndarray  # (n, 3) the solid's own vertices (visual, inertia)
    inertia_diagonal: tuple[float, float, float]
    inertia_orientation: tuple[float, float, float, float]  # xyzw, principal axes in object frame


def _axis_box(obj: ObjectModel) -> tuple[float, float, float] | None:
    if len(obj.faces) != 6:
        return None
    for f in obj.faces.values():
        if np.sort(np.abs(f.normal))[-1] < 1 - 1e-9:
            return None
    lo, hi = obj.vertices.min(axis=0), obj.vertices.max(axis=0)
    if np.abs(lo + hi).max() > 1e-9:
        return None
    return tuple(float(x) for x in (hi - lo) / 2)  # type: ignore[return-value]


def shrink_convex(vertices: np.ndarray, normals: list[np.ndarray], offsets: list[float],
                  margin: float) -> np.ndarray:
    """Move every plane n.x = c inward by `margin`; each vertex re-solved from its own planes."""
    out = []
    for v in vertices:
        rows = [(n, c) for n, c in zip(normals, offsets, strict=True) if abs(n @ v - c) < 1e-7]
        a = np.array([n for n, _ in rows])
        b = np.array([c - margin for _, c in rows])
        x, *_ = np.linalg.lstsq(a, b, rcond=None)
        out.append(x)
    return np.array(out)


ROUND_QUAD_SEGS = 6  # arc segments per quarter turn of a rounded edge


def _rounded_prism(obj: ObjectModel, radius: float) -> np.ndarray | None:
    """Vertices of the solid whose long (z) edges are rounded with `radius`, as `vftwin objects
    new --round-edges` authors it (the prism is extruded along z): the cross-section inset by
    the radius and grown back round. None when the faces are not a prism along z. A box is
    built from its extents (the curved prism's collision shape, unchanged since it was
    measured); any other prism from its top face's outline, in the frame of
    `obj.vertices - obj.centroid`."""
    hb = _axis_box(obj)
    if hb is not None:  # z, whichever axis is the longest (it rounded the longest before)
        a, b = hb[0], hb[1]
        sec = box(-a + radius, -b + radius, a - radius, b - radius).buffer(
            radius, quad_segs=ROUND_QUAD_SEGS)
        ring = np.asarray(Polygon(sec).exterior.coords[:-1])
        return np.array([[u, w, z] for z in (-hb[2], hb[2]) for u, w in ring])
    if any(1e-9 < abs(float(f.normal[2])) < 1 - 1e-9 for f in obj.faces.values()):
        return None  # a face neither along z nor across it: not a prism along z
    v = obj.vertices - obj.centroid
    lo, hi = float(v[:, 2].min()), float(v[:, 2].max())
    top = MultiPoint(v[np.abs(v[:, 2] - hi) < 1e-9][:, :2]).convex_hull
    sec = top.buffer(-radius, join_style="mitre")
    if sec.is_empty or sec.geom_type != "Polygon":
        return None
    sec = sec.buffer(radius, quad_segs=ROUND_QUAD_SEGS)
    ring = np.asarray(sec.exterior.coords[:-1])
    return np.array([[u, w, z] for z in (lo, hi) for u, w in ring])


def object_shape(obj: ObjectModel, size_scale: float = 1.0) -> ObjectShape:
    radius = float(obj.shape.get("round_edges") or 0.0)
    true_v = _rounded_prism(obj, radius) if radius > 0 else None
    if true_v is None:
        true_v = obj.vertices - obj.centroid
    true_v = np.asarray(true_v, dtype=float) * size_scale
    hull = trimesh.convex.convex_hull(true_v)
    hull.density = obj.mass / hull.volume
    inertia = np.asarray(hull.moment_inertia)  # about the centre of mass, object axes
    if np.abs(inertia - np.diag(np.diag(inertia))).max() < 1e-12:
        diag, quat = tuple(np.diag(inertia)), (0.0, 0.0, 0.0, 1.0)
    else:
        w, vecs = np.linalg.eigh(inertia)
        if np.linalg.det(vecs) < 0:
            vecs[:, 0] = -vecs[:, 0]
        diag = tuple(w)
        quat = quat_from_matrix(vecs)
    hb = _axis_box(obj) if radius <= 0 else None
    if hb is not None:
        return ObjectShape(
            "box", tuple(h * size_scale for h in hb), None, true_v,  # type: ignore[arg-type]
            diag, quat,  # type: ignore[arg-type]
        )
    normals = [np.asarray(n, dtype=float) for n in hull.facets_normal]
    offsets = [float(n @ hull.vertices[hull.faces[f[0]][0]])
               for n, f in zip(normals, hull.facets, strict=True)]
    # triangles that belong to no coplanar facet are planes of their own (rounded edges)
    in_facet = set(int(i) for f in hull.facets for i in f)
    for i, tri in enumerate(hull.faces):
        if i not in in_facet:
            n = np.asarray(hull.face_normals[i], dtype=float)
            normals.append(n)
            offsets.append(float(n @ hull.vertices[tri[0]]))
    shrunk = shrink_convex(np.asarray(hull.vertices), normals, offsets, MESH_MARGIN)
    return ObjectShape("mesh", None, shrunk, true_v, diag, quat)  # type: ignore[arg-type]


# PyBullet's createCollisionShapeArray keeps at most this many shapes of a compound and drops
# the rest without a word (measured: 17 and 32 boxes give a compound of 16)
MAX_COMPOUND_SHAPES = 16


def slabs(vertices: np.ndarray, thickness: float) -> list[np.ndarray]:
    """The convex hull of `vertices` cut across its z axis into slabs about `thickness` thick
    (at least one), each slab's vertices: a mesh object's collision shape (`TwinParams.
    object_slab`). Bullet makes one contact manifold per convex shape: a pad pressed on one
    hull's face gets a single point at first touch and 2-3 after a second, where a box gets
    4, so the object turns about the line of two points; one hull per slab gives each slab its
    own manifold. Cut from the shrunk hull: every slab's margin grows back the same outer
    surface, and the union of the grown slabs is the grown hull exactly. At most
    MAX_COMPOUND_SHAPES slabs (thicker ones on an object longer than that many `thickness`):
    PyBullet's compound would leave the others out, and the object's end without collision."""
    hull = trimesh.convex.convex_hull(np.asarray(vertices, dtype=float))
    z0, z1 = float(hull.vertices[:, 2].min()), float(hull.vertices[:, 2].max())
    k = max(1, int(round((z1 - z0) / thickness))) if thickness > 0 else 1
    k = min(k, MAX_COMPOUND_SHAPES)
    out = []
    for i in range(k):
        m = hull
        if i > 0:
            m = trimesh.intersections.slice_mesh_plane(
                m, [0.0, 0.0, 1.0], [0.0, 0.0, z0 + i * (z1 - z0) / k], cap=True)
        if i < k - 1:
            m = trimesh.intersections.slice_mesh_plane(
                m, [0.0, 0.0, -1.0], [0.0, 0.0, z0 + (i + 1) * (z1 - z0) / k], cap=True)
        out.append(np.asarray(trimesh.convex.convex_hull(m.vertices).vertices, dtype=float))
    return out
