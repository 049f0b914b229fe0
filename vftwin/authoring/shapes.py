"""Prism-like shapes: cross-sections, their planning faces and the face-numbering convention.

Convention (the shipped paper objects follow it): a prism is extruded along +z and centred on its
centroid. Faces are numbered by `vftwin.authoring.faces.canonical_faces`: sides 1..N
counter-clockwise seen from +z, starting with the first side whose outward normal is at or
counter-clockwise after -y; the top (+z) face is N+1, the bottom (-z) face N+2. A side face's
vertices start at the bottom of its counter-clockwise edge, so its 2-D frame has `u` along the
cross-section edge and `v` = +z.
"""

from __future__ import annotations

import math

import numpy as np

from vftwin.authoring.polytope import PlanarFace
from vftwin.errors import InputError

MIN_SIZE = 1e-4  # m: smaller dimensions are taken for a typo
MAX_SIZE = 1.0  # m: larger ones are probably millimetres


def check_length(value: float, what: str) -> float:
    from vftwin.units import check_length as length  # the one units policy

    return length(value, what)


def parse_points(text: str, dim: int, what: str) -> np.ndarray:
    """'x1,y1[,z1] x2,y2[,z2] ...' -> (n, dim) array of finite numbers."""
    names = {2: ("'x,y' pairs", "a pair of numbers"), 3: ("'x,y,z' triples", "three numbers")}
    form, one = names[dim]
    pts = []
    for tok in text.replace(";", " ").split():
        parts = tok.split(",")
        if len(parts) != dim:
            raise InputError(f"{what}: expected {form} separated by spaces, got {tok!r}")
        try:
            pts.append([float(p) for p in parts])
        except ValueError:
            raise InputError(f"{what}: {tok!r} is not {one}") from None
    arr = np.array(pts, dtype=float).reshape(-1, dim)
    if not np.isfinite(arr).all():
        raise InputError(f"{what}: coordinates must be finite numbers")
    return arr


def parse_points_2d(text: str, what: str = "--prism") -> np.ndarray:
    """'x1,y1 x2,y2 ...' -> (n, 2) array."""
    return parse_points(text, 2, what)


def signed_area(ring: np.ndarray) -> float:
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def area_centroid(ring: np.ndarray) -> np.ndarray:
    x, y = ring[:, 0], ring[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    a = 0.5 * cr.sum()
    return np.array([((x + xn) * cr).sum(), ((y + yn) * cr).sum()]) / (6.0 * a)


def check_cross_section(pts: np.ndarray, what: str = "--prism") -> np.ndarray:
    """Validate a convex polygon; return it counter-clockwise (seen from +z)."""
    if len(pts) < 3:
        raise InputError(f"{what}: a cross-section needs at least 3 points, got {len(pts)}")
    scale = float(np.abs(pts - pts.mean(axis=0)).max())
    if scale < MIN_SIZE:
        raise InputError(f"{what}: the cross-section is degenerate (all points together)")
    if scale > MAX_SIZE:
        from vftwin.units import check_coordinates

        check_coordinates([scale], what, MAX_SIZE)
    if signed_area(pts) < 0:
        pts = pts[::-1]
    n = len(pts)
    for i in range(n):
        a, b, c = pts[i - 1], pts[i], pts[(i + 1) % n]
        if np.linalg.norm(b - a) < MIN_SIZE:
            raise InputError(f"{what}: points {(i - 1) % n + 1} and {i + 1} coincide")
        cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        if cross <= 1e-6 * scale * scale:
            kind = "collinear with its neighbours" if cross > -1e-6 * scale * scale else "a dent"
            raise InputError(
                f"{what}: the cross-section is not convex (point {i + 1}, "
                f"({b[0]:g}, {b[1]:g}), is {kind}); give a convex polygon"
            )
    # A convex polygon turns once: a star or self-intersecting ring turns more.
    turn = 0.0
    for i in range(n):
        e1, e2 = pts[i] - pts[i - 1], pts[(i + 1) % n] - pts[i]
        turn += math.atan2(e1[0] * e2[1] - e1[1] * e2[0], float(e1 @ e2))
    if abs(turn - 2 * math.pi) > 1e-6:
        raise InputError(f"{what}: the cross-section crosses itself; give a convex polygon")
    return pts


def rectangle(width: float, depth: float) -> np.ndarray:
    w, d = width / 2, depth / 2
    return np.array([[-w, -d], [w, -d], [w, d], [-w, d]])


def regular_polygon(sides: int, side: float) -> np.ndarray:
    """A regular polygon with one side facing -y (its outward normal), counter-clockwise."""
    if sides < 3:
        raise InputError(f"--regular-prism needs at least 3 sides, got {sides}")
    if sides > 64:
        raise InputError(f"--regular-prism {sides}: at most 64 sides")
    r = side / (2 * math.sin(math.pi / sides))
    ang = -math.pi / 2 - math.pi / sides + 2 * math.pi * np.arange(sides) / sides
    pts = r * np.column_stack([np.cos(ang), np.sin(ang)])
    return np.round(pts, 12) + 0.0


def prism_faces(ring: np.ndarray, height: float) -> list[PlanarFace]:
    """Planning faces of a prism over a counter-clockwise convex ring, z in [-h/2, h/2]."""
    n = len(ring)
    z0, z1 = -height / 2, height / 2
    faces = []
    for i in range(n):
        p, q = ring[i], ring[(i + 1) % n]
        e = q - p
        nrm = np.array([e[1], -e[0], 0.0]) / np.linalg.norm(e)
        verts = np.array([[*p, z0], [*q, z0], [*q, z1], [*p, z1]])
        faces.append(PlanarFace(nrm, verts))
    top = np.column_stack([ring, np.full(n, z1)])
    faces.append(PlanarFace(np.array([0.0, 0.0, 1.0]), top))
    bottom_ring = np.vstack([ring[1], ring[0], ring[:1:-1]])  # p1, p0, p(n-1), ..., p2
    bottom = np.column_stack([bottom_ring, np.full(n, z0)])
    faces.append(PlanarFace(np.array([0.0, 0.0, -1.0]), bottom))
    return faces
