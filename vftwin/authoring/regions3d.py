"""Regions from object-frame points: find the face they lie on, project, take the convex hull.

A point lies on a face when its distance to the face polygon (in 3-D: off the plane and, within
the plane, outside the polygon) is at most a tolerance. The region is the convex hull of the
points in that face's 2-D frame, clipped to the face when the tolerance lets it stick out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import MultiPoint, Polygon

from vftwin.authoring.shapes import parse_points
from vftwin.errors import InputError
from vftwin.model.geometry import Face
from vftwin.model.objects import REGION_TOL, ObjectModel

POINTS3D_TOL = 5e-4  # m: default distance a --points3d point may lie off its face
SAME_REGION_AREA = 1e-9  # m^2: symmetric difference below which two regions are the same


def parse_points_3d(text: str, what: str = "--points3d") -> np.ndarray:
    """'x1,y1,z1 x2,y2,z2 ...' (metres) -> (n, 3) array, at least 3 points."""
    from vftwin.units import check_coordinates

    arr = parse_points(text, 3, what)
    if len(arr) < 3:
        raise InputError(f"{what}: a region needs at least 3 points, got {len(arr)}")
    check_coordinates(arr.ravel(), what)
    return arr


def face_distances(face: Face, pts: np.ndarray) -> np.ndarray:
    """Distance (m) of each object-frame point to the face polygon."""
    p = np.asarray(pts, dtype=float)
    off_plane = (p - face.centroid) @ face.normal
    p2 = face.to_2d(p)
    outside = shapely.distance(face.polygon, shapely.points(p2))
    return np.hypot(off_plane, outside)


def distance_table(obj: ObjectModel, pts: np.ndarray) -> dict[str, np.ndarray]:
    return {fid: face_distances(f, pts) for fid, f in obj.faces.items()}


def nearest_faces(table: dict[str, np.ndarray]) -> tuple[list[str], np.ndarray]:
    """Per point: the nearest face's id and its distance."""
    ids = list(table)
    d = np.column_stack([table[f] for f in ids])
    k = d.argmin(axis=1)
    return [ids[i] for i in k], d[np.arange(len(k)), k]


def _fmt_point(p: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in p) + ")"


def check_on_faces(obj: ObjectModel, pts: np.ndarray, tol: float, what: str) -> None:
    """InputError naming every point farther than `tol` from every face, and by how much."""
    near, dist = nearest_faces(distance_table(obj, pts))
    bad = np.flatnonzero(dist > tol)
    if len(bad) == 0:
        return
    shown = "; ".join(
        f"point {i + 1} {_fmt_point(pts[i])} is {dist[i] * 1e3:.2f} mm from face {near[i]}"
        for i in bad[:6]
    )
    more = f" and {len(bad) - 6} more" if len(bad) > 6 else ""
    raise InputError(
        f"{what}: {len(bad)} of {len(pts)} point(s) lie off every face of {obj.name} "
        f"(tolerance {tol * 1e3:.2f} mm): {shown}{more}"
    )


def hull_on_face(face: Face, pts2: np.ndarray) -> Polygon:
    """Convex hull of face-frame points, clipped to the face only if it sticks out of it."""
    hull = MultiPoint([(float(u), float(v)) for u, v in pts2]).convex_hull
    if not isinstance(hull, Polygon) or hull.area <= 1e-12:
        return Polygon()
    if hull.difference(face.polygon).area > REGION_TOL * max(hull.length, 1e-9):
        clipped = hull.intersection(face.polygon)
        hull = clipped if isinstance(clipped, Polygon) else Polygon()
    return hull


@dataclass(frozen=True)
class FacePolygon:
    face: str
    polygon: Polygon  # face frame, counter-clockwise
    max_distance: float  # m, of the points used to the face


def region_from_points3d(
    obj: ObjectModel, pts: np.ndarray, tol: float = POINTS3D_TOL, what: str = "--points3d"
) -> FacePolygon:
    """The one face every point lies on and the points' convex hull on it."""
    if not (tol > 0 and np.isfinite(tol)):
        raise InputError(f"{what}: the tolerance must be a positive length in metres")
    check_on_faces(obj, pts, tol, what)
    table = distance_table(obj, pts)
    holding = [fid for fid, d in table.items() if d.max() <= tol]
    if not holding:
        best = max(table, key=lambda f: int((table[f] <= tol).sum()))
        off = np.flatnonzero(table[best] > tol)
        shown = ", ".join(f"point {i + 1} is {table[best][i] * 1e3:.2f} mm off it" for i in off[:6])
        raise InputError(
            f"{what}: no single face of {obj.name} holds all the points: the best, face {best}, "
            f"holds {len(pts) - len(off)} of {len(pts)} ({shown}); give one region per face"
        )
    fid = min(holding, key=lambda f: float(table[f].max()))
    face = obj.faces[fid]
    poly = hull_on_face(face, face.to_2d(pts))
    if poly.is_empty:
        raise InputError(
            f"{what}: the points are collinear on face {fid}: their convex hull has no area"
        )
    return FacePolygon(fid, poly, float(table[fid].max()))


def polygon_coords(poly: Polygon) -> list[list[float]]:
    return [[float(u), float(v)] for u, v in np.asarray(poly.exterior.coords[:-1])]


def same_region(a: Polygon, b: Polygon, tol: float = SAME_REGION_AREA) -> bool:
    return a.symmetric_difference(b).area <= tol


def min_goal_area() -> float:
    """The smallest pad footprint (m^2) the planner accepts: its `min_contact_area`.

    A goal patch smaller than that can never hold a whole contact, so no grasp ends in it.
    """
    from vftwin.planner.problem import Problem

    return float(Problem.__dataclass_fields__["min_contact_area"].default)


def check_pad_footprint(name: str, poly: Polygon, face: str, what: str = "") -> None:
    floor = min_goal_area()
    if poly.area < floor:
        raise InputError(
            f"{what + ': ' if what else ''}region {name} on face {face} is "
            f"{poly.area * 1e6:.1f} mm², smaller than a pad's footprint "
            f"({floor * 1e6:.0f} mm², the planner's min_contact_area): no contact fits in it"
        )
