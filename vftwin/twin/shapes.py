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
from shapely.geometry import Polygon, box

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


def _rounded_prism(obj: ObjectModel, radius: float) -> np.ndarray | None:
    """Vertices of a box whose edges along its longest axis are rounded (the curved prism)."""
    hb = _axis_box(obj)
    if hb is None:
        return None
    long_axis = int(np.argmax(hb))
    others = [i for i in range(3) if i != long_axis]
    a, b = hb[others[0]], hb[others[1]]
    sec = box(-a + radius, -b + radius, a - radius, b - radius).buffer(radius, quad_segs=6)
    ring = np.asarray(Polygon(sec).exterior.coords[:-1])
    pts = []
    for s in (-hb[long_axis], hb[long_axis]):
        for u, w in ring:
            p = np.zeros(3)
            p[others[0]], p[others[1]], p[long_axis] = u, w, s
            pts.append(p)
    return np.array(pts)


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
