"""Convex polytopes as lists of planar faces, and their half-space construction by clipping."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vftwin.errors import InputError

WELD_TOL = 1e-9  # m: vertices closer than this are one vertex
_EPS = 1e-12  # m: a vertex this close to a clipping plane counts as on it


@dataclass(frozen=True, eq=False)
class PlanarFace:
    """A face of a convex polytope: outward unit normal, vertices counter-clockwise from outside."""

    normal: np.ndarray  # (3,)
    vertices: np.ndarray  # (n, 3)

    @property
    def area_vector(self) -> np.ndarray:
        v = self.vertices
        return 0.5 * np.cross(v, np.roll(v, -1, axis=0)).sum(axis=0)

    @property
    def area(self) -> float:
        return float(np.linalg.norm(self.area_vector))


def order_ccw(points: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Points of a convex planar polygon sorted counter-clockwise seen from the tip of `normal`."""
    c = points.mean(axis=0)
    u = _any_perpendicular(normal)
    v = np.cross(normal, u)
    d = points - c
    ang = np.arctan2(d @ v, d @ u)
    return points[np.argsort(ang, kind="stable")]


def _any_perpendicular(n: np.ndarray) -> np.ndarray:
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, a)
    return u / np.linalg.norm(u)


def _dedupe(points: list[np.ndarray]) -> list[np.ndarray]:
    out: list[np.ndarray] = []
    for p in points:
        if all(np.linalg.norm(p - q) > WELD_TOL for q in out):
            out.append(p)
    return out


def _edge_cut(a: np.ndarray, sa: float, b: np.ndarray, sb: float) -> np.ndarray:
    # Canonical endpoint order, so the two faces sharing an edge get bit-identical cut points.
    if tuple(b) < tuple(a):
        a, sa, b, sb = b, sb, a, sa
    t = sa / (sa - sb)
    return a + t * (b - a)


def _clip_polygon(
    poly: np.ndarray, n: np.ndarray, h: float
) -> tuple[np.ndarray | None, list[np.ndarray]]:
    """Keep the part of `poly` with n.x <= h; return it and the points on the cutting plane."""
    s = poly @ n - h
    if (s <= _EPS).all():
        return poly, [p for p, si in zip(poly, s, strict=True) if abs(si) <= _EPS]
    if (s >= -_EPS).all():
        return None, [p for p, si in zip(poly, s, strict=True) if abs(si) <= _EPS]
    kept: list[np.ndarray] = []
    on_plane: list[np.ndarray] = []
    m = len(poly)
    for i in range(m):
        a, b = poly[i], poly[(i + 1) % m]
        sa, sb = s[i], s[(i + 1) % m]
        if sa <= _EPS:
            kept.append(a)
            if abs(sa) <= _EPS:
                on_plane.append(a)
        if (sa < -_EPS and sb > _EPS) or (sa > _EPS and sb < -_EPS):
            p = _edge_cut(a, sa, b, sb)
            kept.append(p)
            on_plane.append(p)
    kept = _dedupe(kept)
    return (np.array(kept) if len(kept) >= 3 else None), on_plane


def _box_faces(lo: np.ndarray, hi: np.ndarray) -> list[tuple[int, PlanarFace]]:
    faces = []
    for ax in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[ax] = sign
            corners = []
            for i in (0, 1):
                for j in (0, 1):
                    p = np.where(n > 0, hi, lo).astype(float)
                    a1, a2 = [k for k in range(3) if k != ax]
                    p[a1] = (lo, hi)[i][a1]
                    p[a2] = (lo, hi)[j][a2]
                    corners.append(p)
            faces.append((-1 - len(faces), PlanarFace(n, order_ccw(np.array(corners), n))))
    return faces


def clip_polytope(
    normals: Sequence[np.ndarray], offsets: Sequence[float], lo: np.ndarray, hi: np.ndarray
) -> list[tuple[int, PlanarFace]]:
    """The polytope {x : n_i.x <= h_i} inside the box [lo, hi], as (plane index, face) pairs.

    Faces of the bounding box carry negative indices; a result holding one means the planes
    alone do not bound the solid.
    """
    faces = _box_faces(np.asarray(lo, float), np.asarray(hi, float))
    for k, (n, h) in enumerate(zip(normals, offsets, strict=True)):
        n = np.asarray(n, dtype=float)
        new_faces: list[tuple[int, PlanarFace]] = []
        cap: list[np.ndarray] = []
        for fid, f in faces:
            poly, on_plane = _clip_polygon(f.vertices, n, float(h))
            cap += on_plane
            if poly is not None:
                new_faces.append((fid, PlanarFace(f.normal, poly)))
        if any((f.vertices @ n - h > _EPS).any() for _, f in faces):
            cap = _dedupe(cap)
            if len(cap) >= 3:
                new_faces.append((k, PlanarFace(n, order_ccw(np.array(cap), n))))
        faces = new_faces
        if len(faces) < 4:
            raise InputError("the face planes enclose no solid (degenerate shape)")
    return faces


def volume_and_centroid(faces: Sequence[PlanarFace]) -> tuple[float, np.ndarray]:
    """Volume and volume centroid of a closed polytope (cones from an interior point)."""
    ref = np.vstack([f.vertices for f in faces]).mean(axis=0)
    vol = 0.0
    moment = np.zeros(3)
    for f in faces:
        v = f.vertices
        for i in range(1, len(v) - 1):
            a, b, c = v[0] - ref, v[i] - ref, v[i + 1] - ref
            dv = float(np.dot(a, np.cross(b, c))) / 6.0
            vol += dv
            moment += dv * (a + b + c) / 4.0
    if vol <= 0:
        raise InputError("the shape has no volume (degenerate)")
    return vol, ref + moment / vol
