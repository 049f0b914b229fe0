"""Face numbering and vertex order: the same convention for prisms and for hulls of meshes.

Faces whose normal is within 45 degrees of the xy plane are "sides", numbered first,
counter-clockwise seen from +z starting at -y; then faces pointing up, then down. Each face's
vertex list starts where its first edge runs most nearly along `u_pref`: horizontal and
counter-clockwise around +z on sides, +x on an upward face and -x on a downward one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vftwin.authoring.polytope import PlanarFace

_Z = np.array([0.0, 0.0, 1.0])


def _sort_key(f: PlanarFace) -> tuple[int, float, float]:
    n = f.normal
    group = 0 if abs(n[2]) <= math.sqrt(0.5) + 1e-9 else (1 if n[2] > 0 else 2)
    az = (math.atan2(n[1], n[0]) + math.pi / 2) % (2 * math.pi)
    if az > 2 * math.pi - 1e-6:
        az = 0.0
    return group, round(az, 6), round(-abs(float(n[2])), 6)


def preferred_u(normal: np.ndarray) -> np.ndarray:
    side = np.cross(_Z, normal)
    if np.linalg.norm(side) > 0.2:
        return side / np.linalg.norm(side)
    return np.array([1.0, 0.0, 0.0]) if normal[2] > 0 else np.array([-1.0, 0.0, 0.0])


def rotate_start(f: PlanarFace) -> PlanarFace:
    v = f.vertices
    e = np.roll(v, -1, axis=0) - v
    e = e / np.linalg.norm(e, axis=1)[:, None]
    score = np.round(e @ preferred_u(f.normal), 9)
    start = int(np.argmax(score))
    return PlanarFace(f.normal, np.roll(v, -start, axis=0))


def canonical_faces(faces: Sequence[PlanarFace]) -> list[PlanarFace]:
    """Faces in catalog order with canonical first vertices (ids are 1, 2, ... in this order)."""
    return [rotate_start(f) for f in sorted(faces, key=_sort_key)]
