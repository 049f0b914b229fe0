"""Rounded long edges: a convex cross-section with its corners replaced by arcs of radius r."""

from __future__ import annotations

import math

import numpy as np

from vftwin.errors import InputError

ARC_STEP = math.pi / 16  # rad: arc segment angle (8 segments per right angle)


def _outward_normal(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    e = (q - p) / np.linalg.norm(q - p)
    return np.array([e[1], -e[0]])


def corner_insets(ring: np.ndarray, radius: float) -> np.ndarray:
    """Distance along each edge from corner i to where its arc of `radius` starts."""
    n = len(ring)
    out = np.empty(n)
    for i in range(n):
        n_prev = _outward_normal(ring[i - 1], ring[i])
        n_next = _outward_normal(ring[i], ring[(i + 1) % n])
        phi = math.atan2(n_prev[0] * n_next[1] - n_prev[1] * n_next[0], float(n_prev @ n_next))
        out[i] = radius * math.tan(phi / 2)
    return out


def check_radius(ring: np.ndarray, radius: float) -> np.ndarray:
    """Reject radii that leave a side without a flat part; return the corner insets."""
    if not math.isfinite(radius) or radius <= 0:
        raise InputError(f"--round-edges must be a positive radius in metres, got {radius}")
    t = corner_insets(ring, radius)
    n = len(ring)
    for i in range(n):
        length = float(np.linalg.norm(ring[(i + 1) % n] - ring[i]))
        flat = length - t[i] - t[(i + 1) % n]
        if flat < 1e-4:
            raise InputError(
                f"--round-edges {radius}: side {i + 1} ({length * 1e3:.1f} mm long) would keep "
                f"{max(flat, 0) * 1e3:.2f} mm of flat face; the planner needs flat faces, "
                "use a smaller radius"
            )
    return t


def rounded_ring(ring: np.ndarray, radius: float) -> np.ndarray:
    """The counter-clockwise ring with every corner replaced by an arc of `radius`."""
    check_radius(ring, radius)
    n = len(ring)
    pts: list[np.ndarray] = []
    for i in range(n):
        n_prev = _outward_normal(ring[i - 1], ring[i])
        n_next = _outward_normal(ring[i], ring[(i + 1) % n])
        # Arc centre: `radius` inside both edge lines.
        centre = ring[i] + np.linalg.solve(np.vstack([n_prev, n_next]), [-radius, -radius])
        a0 = math.atan2(n_prev[1], n_prev[0])
        phi = math.atan2(n_prev[0] * n_next[1] - n_prev[1] * n_next[0], float(n_prev @ n_next))
        k = max(1, math.ceil(phi / ARC_STEP - 1e-9))
        for j in range(k + 1):
            a = a0 + phi * j / k
            pts.append(centre + radius * np.array([math.cos(a), math.sin(a)]))
    return np.round(np.array(pts), 12) + 0.0
