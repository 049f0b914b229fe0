"""Regions from a marked scan: coloured points of a point cloud, placed in the object frame.

The scan (PLY, PCD, XYZ... anything Open3D reads as a point cloud) holds the marked patch,
coloured, and optionally the rest of the object in other colours. The marked points are taken
by colour (or all points of a patch-only file), moved into the object frame by the object's pose
in the scan frame, assigned to the face they are nearest to (within a tolerance), and each face's
points give one region: their convex hull on that face.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPoint, Polygon

from vftwin.authoring.regions3d import distance_table, nearest_faces
from vftwin.errors import InputError
from vftwin.model.geometry import Face
from vftwin.model.objects import ObjectModel
from vftwin.storage import read_json

SCAN_TOL = 1e-3  # m: default distance a scanned point may lie off its face
COLOR_TOL = 40.0  # default distance in RGB (0-255 per channel)
MIN_FACE_SHARE = 0.02  # a face with fewer of the used points than this is a stray, not a patch
SIMPLIFY_TOL = 1e-5  # m: hull vertices closer than this to a straight edge are dropped
POSE_SCHEMA = "vftwin-pose/1"
REGISTER_MAX_DIST = 0.005  # m: ICP correspondences farther apart are ignored
REGISTER_SAMPLES = 40000  # target points spread over the object's faces
REGISTER_MIN_FITNESS = 0.5  # share of scan points that must find a face


@dataclass
class Scan:
    points: np.ndarray  # (n, 3) m, scan frame
    colors: np.ndarray | None  # (n, 3) 0-255, or None when the file has none


@dataclass(frozen=True)
class FacePatch:
    face: str
    polygon: Polygon  # face frame
    points: int
    rms_distance: float  # m, of the face's points to its plane
    max_distance: float  # m


@dataclass
class ScanFit:
    total: int  # points in the file
    selected: int  # marked points (by colour, or all)
    rejected_off_faces: int  # marked points farther than the tolerance from every face
    rejected_stray: int  # marked points on faces holding too few of them
    patches: list[FacePatch] = field(default_factory=list)
    stray_faces: list[str] = field(default_factory=list)
    registration: dict | None = None  # ICP fit with --register

    @property
    def used(self) -> int:
        return sum(p.points for p in self.patches)

    @property
    def rejected(self) -> int:
        return self.rejected_off_faces + self.rejected_stray


@contextmanager
def _quiet_native_output() -> Iterator[None]:
    """Send what C++ code writes to fds 1 and 2 to /dev/null while the block runs."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)


def load_scan(path: Path) -> Scan:
    import open3d as o3d

    path = Path(path)
    if not path.is_file():
        raise InputError("no such scan file", str(path))
    with _quiet_native_output():  # Open3D's reader prints its own warnings on bad files
        cloud = o3d.io.read_point_cloud(str(path))
    pts = np.asarray(cloud.points, dtype=float)
    if len(pts) == 0:
        raise InputError("Open3D read no points from it (not a point cloud or empty)", str(path))
    if not np.isfinite(pts).all():
        raise InputError("it holds non-finite coordinates", str(path))
    colors = np.asarray(cloud.colors, dtype=float) * 255.0 if cloud.has_colors() else None
    return Scan(pts, colors)


def parse_color(text: str) -> np.ndarray:
    parts = text.replace(",", " ").split()
    try:
        c = np.array([float(p) for p in parts], dtype=float)
    except ValueError:
        raise InputError(f"--color: expected 'R,G,B' (0-255), got {text!r}") from None
    if c.shape != (3,) or not np.isfinite(c).all() or c.min() < 0 or c.max() > 255:
        raise InputError(f"--color: expected three numbers 0-255 'R,G,B', got {text!r}")
    return c


def select_marked(scan: Scan, color: np.ndarray | None, tol: float, where: str) -> np.ndarray:
    """Indices of the marked points: within `tol` of `color` in RGB, or all without a colour."""
    if color is None:
        return np.arange(len(scan.points))
    if not (tol >= 0 and math.isfinite(tol)):
        raise InputError("--color-tolerance must be a number >= 0 (RGB units, 0-255)")
    if scan.colors is None:
        raise InputError("--color given but the scan has no colours", where)
    dist = np.linalg.norm(scan.colors - color, axis=1)
    picked = np.flatnonzero(dist <= tol)
    if len(picked) == 0:
        k = int(dist.argmin())
        near = ",".join(f"{x:.0f}" for x in scan.colors[k])
        raise InputError(
            f"no point has a colour within {tol:g} of {','.join(f'{x:g}' for x in color)} "
            f"(the nearest colour in the scan is {near}, {dist[k]:.0f} away; "
            "raise --color-tolerance or check --color)",
            where,
        )
    return picked


def read_pose(path: Path) -> np.ndarray:
    """4x4 pose of the object frame in the scan frame (p_scan = R p_object + t)."""
    doc = read_json(path, "pose file")
    where = str(path)
    if not isinstance(doc, dict) or doc.get("schema") != POSE_SCHEMA:
        raise InputError(f"expected a JSON object with schema {POSE_SCHEMA!r}", where)
    try:
        if "matrix" in doc:
            m = np.array(doc["matrix"], dtype=float)
            if m.shape != (4, 4):
                raise ValueError
        else:
            import open3d as o3d

            t = np.array(doc["position"], dtype=float)
            q = np.array(doc["quaternion_xyzw"], dtype=float)
            if t.shape != (3,) or q.shape != (4,) or np.linalg.norm(q) < 1e-9:
                raise ValueError
            q = q / np.linalg.norm(q)
            m = np.eye(4)
            m[:3, :3] = o3d.geometry.get_rotation_matrix_from_quaternion(q[[3, 0, 1, 2]])
            m[:3, 3] = t
    except (KeyError, TypeError, ValueError):
        raise InputError(
            "needs 'matrix' (4x4) or 'position' [x, y, z] (m) and 'quaternion_xyzw'", where
        ) from None
    r = m[:3, :3]
    if not np.isfinite(m).all() or np.abs(r @ r.T - np.eye(3)).max() > 1e-6 or (
        np.linalg.det(r) < 0
    ):
        raise InputError("the rotation part is not a rotation matrix", where)
    return m


def to_object_frame(points: np.ndarray, pose: np.ndarray | None) -> np.ndarray:
    if pose is None:
        return points
    return (points - pose[:3, 3]) @ pose[:3, :3]


def patch_polygon(face: Face, pts2: np.ndarray, noise: float) -> Polygon:
    """The points' convex hull less the scanner noise, on the face.

    The hull of noisy points overshoots the patch by about the in-plane noise; the points' rms
    distance to the face plane estimates it (isotropic noise), so the hull is shrunk by that,
    clipped to the face and simplified to SIMPLIFY_TOL (a subset of its vertices: still convex).
    """
    hull = MultiPoint([(float(u), float(v)) for u, v in pts2]).convex_hull
    if not isinstance(hull, Polygon) or hull.area <= 1e-12:
        return Polygon()
    if noise > 0:
        hull = hull.buffer(-noise, join_style="mitre")
    poly = hull.intersection(face.polygon).simplify(SIMPLIFY_TOL)
    return poly if isinstance(poly, Polygon) and poly.area > 1e-12 else Polygon()


def face_samples(obj: ObjectModel, n_target: int = REGISTER_SAMPLES) -> tuple:
    """Points on every face on a square grid, with the face normals: the ICP target."""
    total = sum(f.area for f in obj.faces.values())
    step = math.sqrt(total / n_target)
    pts, normals = [], []
    for f in obj.faces.values():
        u0, v0, u1, v1 = f.polygon.bounds
        uu, vv = np.meshgrid(np.arange(u0 + step / 2, u1, step), np.arange(v0 + step / 2, v1, step))
        p2 = np.column_stack([uu.ravel(), vv.ravel()])
        p2 = p2[shapely.contains_xy(f.polygon, p2[:, 0], p2[:, 1])]
        pts.append(f.to_3d(p2))
        normals.append(np.tile(f.normal, (len(p2), 1)))
    return np.vstack(pts), np.vstack(normals)


def register(obj: ObjectModel, points: np.ndarray, init: np.ndarray) -> tuple[np.ndarray, dict]:
    """Refine the scan-to-object transform by point-to-plane ICP of every scan point on the faces.

    `init` maps scan points to the object frame (the inverse of the object's pose in the scan).
    Returns the refined transform and the fit (fitness, inlier rms, correction from `init`).
    """
    import open3d as o3d

    reg = o3d.pipelines.registration
    target_pts, target_n = face_samples(obj)
    target = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(target_pts))
    target.normals = o3d.utility.Vector3dVector(target_n)
    source = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    res = reg.registration_icp(
        source, target, REGISTER_MAX_DIST, init, reg.TransformationEstimationPointToPlane(),
        reg.ICPConvergenceCriteria(max_iteration=60),
    )
    t = np.asarray(res.transformation, dtype=float)
    if res.fitness < REGISTER_MIN_FITNESS:
        raise InputError(
            f"--register: only {res.fitness:.0%} of the scan's points came within "
            f"{REGISTER_MAX_DIST * 1e3:.0f} mm of {obj.name}'s faces: give a closer --transform"
        )
    d = t @ np.linalg.inv(init)
    angle = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(d[:3, :3]) - 1) / 2))))
    return t, {
        "fitness": float(res.fitness),
        "inlier_rms": float(res.inlier_rmse),
        "correction_mm": float(np.linalg.norm(d[:3, 3]) * 1e3),
        "correction_deg": angle,
    }


def fit_patches(obj: ObjectModel, pts: np.ndarray, tol: float = SCAN_TOL) -> ScanFit:
    """Assign object-frame points to their nearest face and take each face's convex hull."""
    if not (tol > 0 and math.isfinite(tol)):
        raise InputError("--tolerance must be a positive length in metres")
    table = distance_table(obj, pts)
    near, dist = nearest_faces(table)
    near_arr = np.array(near)
    on = dist <= tol
    fit = ScanFit(total=len(pts), selected=len(pts), rejected_off_faces=int((~on).sum()),
                  rejected_stray=0)
    n_on = int(on.sum())
    for fid in obj.faces:
        idx = np.flatnonzero(on & (near_arr == fid))
        if len(idx) == 0:
            continue
        if len(idx) < max(3, MIN_FACE_SHARE * n_on):
            fit.rejected_stray += len(idx)
            fit.stray_faces.append(fid)
            continue
        face = obj.faces[fid]
        p = pts[idx]
        off = (p - face.centroid) @ face.normal
        rms = float(np.sqrt(np.mean(off**2)))
        poly = patch_polygon(face, face.to_2d(p), rms)
        if poly.is_empty:
            fit.rejected_stray += len(idx)
            fit.stray_faces.append(fid)
            continue
        fit.patches.append(
            FacePatch(fid, poly, len(idx), rms, float(np.abs(off).max()))
        )
    return fit


def fit_scan(
    obj: ObjectModel,
    path: Path,
    color: str | None = None,
    color_tol: float = COLOR_TOL,
    pose_file: Path | None = None,
    tol: float = SCAN_TOL,
    register_scan: bool = False,
) -> ScanFit:
    """Read a scan, select its marked points, place them and fit one patch per face.

    With `register_scan`, every point of the scan (marked or not) is registered to the object's
    faces by ICP, starting from the pose, before the marked points are placed.
    """
    scan = load_scan(path)
    pose = read_pose(pose_file) if pose_file is not None else None
    sel = select_marked(scan, parse_color(color) if color is not None else None, color_tol,
                        str(path))
    fit_info = None
    if register_scan:
        init = np.linalg.inv(pose) if pose is not None else np.eye(4)
        to_obj, fit_info = register(obj, scan.points, init)
        pose = np.linalg.inv(to_obj)
    pts = to_object_frame(scan.points[sel], pose)
    fit = fit_patches(obj, pts, tol)
    fit.total, fit.selected, fit.registration = len(scan.points), len(sel), fit_info
    if not fit.patches:
        _, dist = nearest_faces(distance_table(obj, pts))
        raise InputError(
            f"none of the {len(sel)} marked point(s) lies on a face of {obj.name} within "
            f"{tol * 1e3:.2f} mm (median distance {np.median(dist) * 1e3:.2f} mm; is the scan "
            "in the object frame? give --transform POSE.json)",
            str(path),
        )
    return fit
