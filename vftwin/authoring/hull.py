"""Convex hull of a mesh or point cloud (Open3D), with nearly coplanar facets merged into faces.

The hull of a scan has hundreds of small facets. They are grouped into planes: a group starts
from the most common facet direction and takes every facet whose normal is within
`MERGE_ANGLE` of the group's and whose corners lie within `tolerance` of the group's supporting
plane. Groups smaller than `min_face_fraction` of the surface (the bevels that noise leaves along
edges and corners) are dropped, nearly opposite planes are made exactly antiparallel (the hand
grasps parallel faces), and the solid is rebuilt as the intersection of the planes' half-spaces,
so every face is an exact planar convex polygon.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vftwin.authoring.polytope import PlanarFace, clip_polytope
from vftwin.errors import InputError

MERGE_ANGLE = math.radians(25.0)  # facets tilted more than this never join a face
PARALLEL_ANGLE = math.radians(3.0)  # planes this close to opposite are made antiparallel
DEFAULT_TOLERANCE = 0.001  # m: facet corners this close to a face's plane belong to it
DEFAULT_MIN_FACE_FRACTION = 0.01  # of the hull's area


def read_points(path: Path, scale: float = 1.0) -> np.ndarray:
    """Vertices of an OBJ/STL/PLY mesh, or the points of a PLY/PCD/XYZ point cloud, times scale."""
    import open3d as o3d

    if not path.is_file():
        raise InputError("no such file", str(path))
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    pts = np.zeros((0, 3))
    if path.suffix.lower() in (".obj", ".stl", ".ply", ".off", ".gltf", ".glb"):
        mesh = o3d.io.read_triangle_mesh(str(path))
        pts = np.asarray(mesh.vertices, dtype=float)
    if len(pts) == 0 and path.suffix.lower() not in (".stl", ".obj"):
        pts = np.asarray(o3d.io.read_point_cloud(str(path)).points, dtype=float)
    if len(pts) == 0:
        raise InputError(
            "read no vertices or points (empty, or not an OBJ, STL or PLY file)", str(path)
        )
    if not np.isfinite(pts).all():
        raise InputError("holds non-finite coordinates", str(path))
    return pts * float(scale)


def check_solid(points: np.ndarray, where: str) -> None:
    """Reject point sets that span no volume (fewer than 4 points, flat, or a line)."""
    uniq = np.unique(np.round(points, 9), axis=0)
    if len(uniq) < 4:
        raise InputError(f"degenerate mesh: {len(uniq)} distinct points, a solid needs 4", where)
    centred = uniq - uniq.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    if sv[2] <= 1e-6 * sv[0]:
        kind = "on a line" if sv[1] <= 1e-6 * sv[0] else "in one plane"
        raise InputError(f"degenerate mesh: all points lie {kind}, there is no solid", where)


def hull_triangles(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Open3D convex hull: vertices and outward triangles."""
    import open3d as o3d

    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    try:
        mesh, _ = pc.compute_convex_hull(joggle_inputs=False)
    except RuntimeError as e:
        raise InputError(f"degenerate mesh: no convex hull ({e})") from None
    v = np.asarray(mesh.vertices, dtype=float)
    t = np.asarray(mesh.triangles, dtype=np.int64)
    if len(t) < 4:
        raise InputError("degenerate mesh: the convex hull has no volume")
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    inward = (np.cross(b - a, c - a) * ((a + b + c) / 3 - v.mean(axis=0))).sum(axis=1) < 0
    t[inward] = t[inward][:, ::-1]
    return v, t


def _group(
    normals: np.ndarray, areas: np.ndarray, corners: np.ndarray, free: np.ndarray, tol: float
) -> tuple[np.ndarray, float, np.ndarray]:
    """One plane from the free facets: (normal, offset, member mask)."""
    idx = np.flatnonzero(free)
    # Seed: the heaviest cell of a coarse (about 7 degree) grid of normal directions.
    cells = np.round(normals[idx] * 8).astype(np.int64)
    uniq, inv = np.unique(cells, axis=0, return_inverse=True)
    weight = np.bincount(inv.reshape(-1), weights=areas[idx])
    seed = idx[inv.reshape(-1) == int(np.argmax(weight))]
    n = (normals[seed] * areas[seed, None]).sum(axis=0)
    n /= np.linalg.norm(n)
    members = np.zeros(len(normals), dtype=bool)
    for _ in range(3):
        cand = free & (normals @ n >= math.cos(MERGE_ANGLE))
        h = float((corners[cand] @ n).max())
        depth = h - (corners @ n).min(axis=1)
        new = cand & (depth <= tol)
        if not new.any():
            new = np.zeros_like(free)
            new[seed] = True
        members = new
        n = (normals[members] * areas[members, None]).sum(axis=0)
        n /= np.linalg.norm(n)
    h = float((corners[members] @ n).max())
    return n, h, members


def merge_facets(
    v: np.ndarray, t: np.ndarray, tol: float, min_face_fraction: float
) -> list[tuple[np.ndarray, float]]:
    """Supporting planes (normal, offset) of the faces of a hull triangulation, largest first."""
    corners = v[t]  # (m, 3, 3)
    cr = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    areas = 0.5 * np.linalg.norm(cr, axis=1)
    ok = areas > 1e-16
    corners, cr, areas = corners[ok], cr[ok], areas[ok]
    normals = cr / (2 * areas[:, None])
    free = np.ones(len(areas), dtype=bool)
    planes: list[tuple[np.ndarray, float, float]] = []
    while free.any():
        n, h, members = _group(normals, areas, corners, free, tol)
        planes.append((n, h, float(areas[members].sum())))
        free &= ~members
    total = float(areas.sum())
    kept = [p for p in planes if p[2] >= min_face_fraction * total]
    kept.sort(key=lambda p: -p[2])
    return [(p[0], p[1]) for p in kept]


def fit_planes(
    points: np.ndarray, planes: list[tuple[np.ndarray, float]], tol: float
) -> tuple[list[np.ndarray], list[float]]:
    """Least-squares planes through the points of each face, for noisy input.

    A supporting plane touches the outermost noise; the fitted one goes through the middle of
    it. Exact input (every point within 0.1 um of its plane) keeps its supporting planes.
    """
    normals = np.array([n for n, _ in planes])
    offsets = np.array([h for _, h in planes])
    depth = offsets[None, :] - points @ normals.T  # (points, planes), >= 0 inside
    nearest = np.argmin(depth, axis=1)
    groups = []
    for k in range(len(planes)):
        sel = (nearest == k) & (depth[:, k] <= tol)
        groups.append(points[sel])
    exact = all(
        len(g) == 0 or float(depth[nearest == k, k].max()) < 1e-7 for k, g in enumerate(groups)
    )
    out_n = [n.copy() for n in normals]
    if not exact:
        for k, g in enumerate(groups):
            if len(g) >= 10:
                c = g.mean(axis=0)
                m = np.linalg.svd(g - c, full_matrices=False)[2][2]
                out_n[k] = m if m @ normals[k] > 0 else -m
    _make_antiparallel(out_n)
    out_h = []
    for k, n in enumerate(out_n):
        g = groups[k]
        out_h.append(float(offsets[k] if exact or len(g) < 10 else (g @ n).mean()))
    if exact:  # re-support after making planes antiparallel
        out_h = [float((points @ n).max()) for n in out_n]
    return out_n, out_h


def _make_antiparallel(normals: list[np.ndarray]) -> None:
    """Pair nearly opposite normals (closest first) and make each pair exactly opposite."""
    cands = []
    for i in range(len(normals)):
        for j in range(i + 1, len(normals)):
            c = float(normals[i] @ normals[j])
            if c < -math.cos(PARALLEL_ANGLE):
                cands.append((c, i, j))
    used: set[int] = set()
    for _, i, j in sorted(cands):
        if i in used or j in used:
            continue
        m = normals[i] - normals[j]
        m /= np.linalg.norm(m)
        normals[i], normals[j] = m, -m
        used |= {i, j}


def hull_faces(
    points: np.ndarray,
    tolerance: float = DEFAULT_TOLERANCE,
    min_face_fraction: float = DEFAULT_MIN_FACE_FRACTION,
    where: str = "mesh",
) -> list[PlanarFace]:
    """Planar faces of the convex hull of `points`, coplanar facets merged."""
    if tolerance <= 0:
        raise InputError(f"--merge-tolerance must be positive, got {tolerance}")
    if not 0 <= min_face_fraction < 0.5:
        raise InputError(f"--min-face-area must be in [0, 0.5), got {min_face_fraction}")
    check_solid(points, where)
    v, t = hull_triangles(points)
    planes = merge_facets(v, t, tolerance, min_face_fraction)
    normals, offsets = fit_planes(points, planes, tolerance)
    lo, hi = v.min(axis=0), v.max(axis=0)
    pad = 0.5 * float((hi - lo).max()) + 1e-3
    faces = clip_polytope(normals, offsets, lo - pad, hi + pad)
    if any(k < 0 for k, _ in faces):
        raise InputError(
            f"the merged faces do not enclose the hull; lower --min-face-area "
            f"(now {min_face_fraction})",
            where,
        )
    out = [f for _, f in faces]
    total = sum(f.area for f in out)
    small = [f for f in out if f.area < 1e-3 * total]
    if small:  # slivers where dropped bevels left a plane barely cutting a corner
        keep = [(f.normal, float(f.vertices[0] @ f.normal)) for f in out if f not in small]
        faces = clip_polytope([k[0] for k in keep], [k[1] for k in keep], lo - pad, hi + pad)
        if all(k >= 0 for k, _ in faces):
            out = [f for _, f in faces]
    return out
