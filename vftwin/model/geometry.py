"""Planar convex faces of a convex object, their 2-D frames and small vector helpers."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import Polygon

from vftwin.errors import InputError

PLANE_TOL = 1e-6  # m: how far a vertex may lie off its face plane
ANGLE_TOL = 1e-6  # rad-ish tolerance on unit-vector comparisons


def unit(v: np.ndarray | list[float] | tuple[float, ...]) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        raise InputError("zero-length direction vector")
    return a / n


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix for a right-handed rotation of `angle` rad about unit `axis`."""
    x, y, z = np.asarray(axis, dtype=float).tolist()
    n = math.sqrt(x * x + y * y + z * z)
    if n < 1e-12:
        raise InputError("zero-length direction vector")
    x, y, z = x / n, y / n, z / n
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


def unique_rows(a: np.ndarray) -> np.ndarray:
    """The distinct rows of a 2-D array, sorted lexicographically (first column first): what
    `np.unique(a, axis=0)` gives, without the masked-array module that call imports on first
    use (tens of ms of a `vftwin plan` process's start-up)."""
    a = np.asarray(a)
    if len(a) == 0:
        return a.reshape(0, *a.shape[1:])
    s = a[np.lexsort(a.T[::-1])]
    keep = np.ones(len(s), dtype=bool)
    keep[1:] = np.any(s[1:] != s[:-1], axis=1)
    return s[keep]


def key(v: np.ndarray, nd: int = 6) -> tuple[float, ...]:
    """A hashable rounded copy of a vector (directions, points)."""
    return tuple(float(round(x, nd)) + 0.0 for x in v)


def convex_polygon(pts: np.ndarray, what: str, empty: str, where: str | None) -> Polygon:
    """The polygon of the 2-D points `pts`, checked convex and of an area: an InputError
    "WHAT is not convex" or "WHAT is EMPTY" (naming `where`) otherwise."""
    if not is_convex_2d(pts):
        raise InputError(f"{what} is not convex", where)
    poly = Polygon(pts)
    if not poly.is_valid or poly.area <= 1e-12:
        raise InputError(f"{what} is {empty}", where)
    return poly


def is_convex_2d(pts: np.ndarray, tol: float = 1e-12) -> bool:
    """True if the closed 2-D polygon is strictly convex in either orientation."""
    n = len(pts)
    if n < 3:
        return False
    sign = 0.0
    for i in range(n):
        a, b, c = pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
        cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        if abs(cross) <= tol:
            continue
        if sign == 0.0:
            sign = np.sign(cross)
        elif np.sign(cross) != sign:
            return False
    return sign != 0.0


@dataclass(frozen=True, eq=False)
class Face:
    """A planar convex face: vertices counter-clockwise seen from outside."""

    id: str
    normal: np.ndarray
    vertices: np.ndarray  # (n, 3)
    centroid: np.ndarray = field(init=False)
    u_axis: np.ndarray = field(init=False)
    v_axis: np.ndarray = field(init=False)
    polygon: Polygon = field(init=False)  # in the face frame
    area: float = field(init=False)

    def __post_init__(self) -> None:
        n = unit(self.normal)
        verts = np.asarray(self.vertices, dtype=float)
        where = f"face {self.id}"
        if verts.ndim != 2 or verts.shape[1] != 3 or len(verts) < 3:
            raise InputError("needs at least 3 vertices of 3 coordinates", where)
        off = np.abs((verts - verts[0]) @ n)
        if off.max() > PLANE_TOL:
            raise InputError(
                f"vertex {int(off.argmax())} lies {off.max() * 1e3:.3f} mm off the face plane "
                "(normal and vertices disagree)",
                where,
            )
        e = verts[1] - verts[0]
        u = unit(e - (e @ n) * n)  # exactly in the plane even when vertices are rounded
        v = np.cross(n, u)
        c0 = verts.mean(axis=0)
        pts2 = np.column_stack([(verts - c0) @ u, (verts - c0) @ v])
        poly = convex_polygon(pts2, "polygon", "degenerate", where)
        if not poly.exterior.is_ccw:
            raise InputError(
                "vertices run clockwise seen from outside (normal points inward?)", where
            )
        cen2 = np.array(poly.centroid.coords[0])
        centroid = c0 + cen2[0] * u + cen2[1] * v
        pts2 = pts2 - cen2
        object.__setattr__(self, "normal", n)
        object.__setattr__(self, "vertices", verts)
        object.__setattr__(self, "centroid", centroid)
        object.__setattr__(self, "u_axis", u)
        object.__setattr__(self, "v_axis", v)
        object.__setattr__(self, "polygon", Polygon(pts2))
        object.__setattr__(self, "area", float(poly.area))

    def to_2d(self, pts: np.ndarray) -> np.ndarray:
        """Object-frame points (n, 3) to face-frame (n, 2)."""
        d = np.asarray(pts, dtype=float) - self.centroid
        return np.column_stack([d @ self.u_axis, d @ self.v_axis])

    def to_3d(self, pts2: np.ndarray) -> np.ndarray:
        """Face-frame points (n, 2) to object-frame (n, 3)."""
        p = np.asarray(pts2, dtype=float)
        return self.centroid + np.outer(p[:, 0], self.u_axis) + np.outer(p[:, 1], self.v_axis)

    def extent(self, direction: np.ndarray) -> tuple[float, float]:
        s = self.vertices @ direction
        return float(s.min()), float(s.max())

    def edges(self) -> list[tuple[np.ndarray, np.ndarray]]:
        n = len(self.vertices)
        return [(self.vertices[i], self.vertices[(i + 1) % n]) for i in range(n)]
