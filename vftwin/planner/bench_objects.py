"""Objects nobody tuned for: the planner benchmark's random objects and tasks, and the two
objects of issue 14 (an octagonal prism and a scanned box), built with the authoring functions.

Every object is a prism-like solid standing on the table (its axis `+z`); tasks grasp two
parallel side faces with the hand normal along the axis, so rotations walk the belt of side
faces. Sizes are drawn in 0.1 mm steps, so most do not fit the 5 mm lattice. Start values are
drawn off the lattice too. Goals are random sub-rectangles of the faces some rotations reach.

Needs the authoring layer (Open3D for the hulls of point clouds); nothing else imports it.
"""

from __future__ import annotations

import copy
import json
import math
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from shapely import Polygon, contains_xy

from vftwin.errors import VftwinError
from vftwin.model.geometry import unit
from vftwin.model.hand import Hand
from vftwin.model.objects import ObjectModel, object_from_spec

AXIS = np.array([0.0, 0.0, 1.0])
FAMILIES = ("box", "regular_prism", "irregular_prism", "rounded_prism", "scanned")
# families drawn only when asked for (tools/bench_planner.py --families): the default draws
# of a seed stay what they were. truncated_triangle: an equilateral triangle cut unevenly at
# its corners, three parallel face pairs of unequal widths whose opposite faces differ in
# length and position (issue 28's shape on which the unfold heuristic lied)
EXTRA_FAMILIES = ("truncated_triangle",)


def _build(name: str, shape: Any) -> dict[str, Any]:
    from vftwin.authoring.build import author

    return author(name, shape).spec


def octagonal_prism_spec(name: str = "octagon", side: float = 0.012, height: float = 0.07) -> dict:
    from vftwin.authoring.build import regular_prism_shape

    return _build(name, regular_prism_shape(8, side, height, None))


def box_spec(name: str, w: float, d: float, h: float, round_edges: float | None = None) -> dict:
    from vftwin.authoring.build import box_shape

    return _build(name, box_shape(w, d, h, round_edges))


def box_cloud(
    size: tuple[float, float, float], rng: np.random.Generator, tilt_deg: float, noise: float
) -> np.ndarray:
    """Points on the faces of a box whose faces are each tilted by about `tilt_deg` (a plane
    through the face centre), with Gaussian noise of `noise` metres: what a scan gives."""
    w = np.asarray(size, dtype=float) / 2
    pts = []
    for ax in range(3):
        for sgn in (-1.0, 1.0):
            n = np.zeros(3)
            n[ax] = sgn
            other = [a for a in range(3) if a != ax]
            k = 400
            uv = rng.uniform(-1, 1, size=(k, 2)) * w[other]
            p = np.zeros((k, 3))
            p[:, other[0]], p[:, other[1]] = uv[:, 0], uv[:, 1]
            slope = np.tan(np.radians(tilt_deg)) * rng.choice([-1.0, 1.0], size=2)
            p[:, ax] = sgn * w[ax] + uv[:, 0] * slope[0] + uv[:, 1] * slope[1]
            pts.append(p + rng.normal(0.0, noise, size=p.shape))
    return np.vstack(pts)


def prism_cloud(
    ring: np.ndarray, height: float, rng: np.random.Generator, tilt_deg: float, noise: float
) -> np.ndarray:
    """Points on the side faces and caps of a prism over a convex ring, faces tilted, noisy."""
    pts = []
    n = len(ring)
    for i in range(n):
        a, b = ring[i], ring[(i + 1) % n]
        s = rng.uniform(0, 1, size=300)
        zz = rng.uniform(-height / 2, height / 2, size=300)
        out = unit(np.array([b[1] - a[1], a[0] - b[0], 0.0]))
        tilt = np.tan(np.radians(tilt_deg)) * rng.choice([-1.0, 1.0])
        xy = a + np.outer(s, b - a)
        p = np.column_stack([xy, zz]) + np.outer(zz * tilt, out)
        pts.append(p)
    for sgn in (-1.0, 1.0):
        lo, hi = ring.min(axis=0), ring.max(axis=0)
        xy = rng.uniform(lo, hi, size=(600, 2))
        xy = xy[contains_xy(Polygon(ring), xy[:, 0], xy[:, 1])]
        pts.append(np.column_stack([xy, np.full(len(xy), sgn * height / 2)]))
    p = np.vstack(pts)
    return p + rng.normal(0.0, noise, size=p.shape)


def scanned_spec(name: str, points: np.ndarray) -> dict:
    """An object authored from a point cloud file, as `vftwin objects new --from-mesh` does."""
    from vftwin.authoring.build import mesh_shape

    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "scan.xyz"
        f.write_text("\n".join(f"{x:.9f} {y:.9f} {z:.9f}" for x, y, z in points) + "\n")
        return _build(name, mesh_shape(f))


def scanned_box_spec(
    name: str = "scanned_box",
    size: tuple[float, float, float] = (0.03, 0.04, 0.06),
    seed: int = 0,
    tilt_deg: float = 0.1,
    noise: float = 2e-5,
) -> dict:
    return scanned_spec(name, box_cloud(size, np.random.default_rng(seed), tilt_deg, noise))


# -- regions and tasks ---------------------------------------------------------------------
def side_faces(obj: ObjectModel) -> list[str]:
    """The faces around the axis (normals within 3 degrees of horizontal), in belt order."""
    ids = [fid for fid, f in obj.faces.items() if abs(float(f.normal @ AXIS)) < 0.05]
    return sorted(ids, key=lambda f: math.atan2(obj.faces[f].normal[1], obj.faces[f].normal[0]))


def face_box_region(
    obj: ObjectModel, face: str, s_frac: tuple[float, float], t_lim: tuple[float, float]
) -> list[list[float]] | None:
    """The part of a side face between fractions s_frac of its horizontal extent and heights
    t_lim (m, along the axis), as a polygon in the face frame; None if empty."""
    f = obj.faces[face]
    e_s = unit(np.cross(AXIS, f.normal))
    s0, s1 = f.extent(e_s)
    a, b = s0 + s_frac[0] * (s1 - s0), s0 + s_frac[1] * (s1 - s0)
    c = f.centroid
    corners = [
        c + (s - float(c @ e_s)) * e_s + (t - float(c @ AXIS)) * AXIS
        for s, t in ((a, t_lim[0]), (b, t_lim[0]), (b, t_lim[1]), (a, t_lim[1]))
    ]
    clip = Polygon(f.to_2d(np.array(corners)))
    if not clip.exterior.is_ccw:
        clip = Polygon(list(clip.exterior.coords)[::-1])
    region = f.polygon.intersection(clip.buffer(0))
    if region.is_empty or region.area < 1e-6 or not isinstance(region, Polygon):
        return None
    region = region.simplify(1e-7)
    return [[round(float(x), 9), round(float(y), 9)] for x, y in region.exterior.coords[:-1]]


def add_task(
    spec: dict[str, Any],
    name: str,
    left_face: str,
    distal: np.ndarray,
    d: tuple[float, float],
    z: float,
    goals: dict[str, tuple[str, list[list[float]]]],
) -> dict[str, Any]:
    """A copy of `spec` with goal regions (name -> (face, polygon)) and a task added."""
    new = copy.deepcopy(spec)
    for gname, (face, poly) in goals.items():
        new.setdefault("regions", {})[gname] = {"face": face, "polygon": poly}
    obj = object_from_spec(json.loads(json.dumps(new)))
    new.setdefault("tasks", {})[name] = {
        "start": {
            "left_face": left_face,
            "right_face": obj.opposite_face(left_face),
            "distal": [round(float(x), 12) + 0.0 for x in distal],
            "d_left": round(float(d[0]), 9),
            "d_right": round(float(d[1]), 9),
            "z": round(float(z), 9),
        },
        "goals": list(goals),
    }
    return new


def neighbour_task(
    spec: dict[str, Any],
    name: str = "1",
    d: float | tuple[float, float] = 0.1,
    z: float = 0.0,
    t_lim: tuple[float, float] = (-1.0, 1.0),
) -> dict:
    """Issue 14's task: grasp two opposite side faces, goals on the neighbouring faces (one
    rotation ccw away) between heights t_lim (m along the axis; default: the whole faces)."""
    obj = object_from_spec(json.loads(json.dumps(spec)))
    sides = side_faces(obj)
    left = sides[0]
    nl = obj.faces[left].normal
    distal = unit(np.cross(nl, AXIS))  # ccw about the axis: the next face in belt order
    i = sides.index(left)
    nb = sides[(i + 1) % len(sides)]
    nb_opp = obj.opposite_face(nb)
    goals = {}
    for k, f in enumerate((nb, nb_opp)):
        poly = face_box_region(obj, f, (0.0, 1.0), t_lim)
        goals[f"{name}_goal_{k}"] = (f, poly)
    dd = (d, d) if isinstance(d, float) else d
    return add_task(spec, name, left, distal, dd, z, goals)


def random_object(name: str, family: str, rng: np.random.Generator) -> dict[str, Any]:
    from vftwin.authoring.build import regular_prism_shape

    def mm(lo: float, hi: float) -> float:
        return round(float(rng.uniform(lo, hi)), 1) * 1e-3  # 0.1 mm steps: rarely on 5 mm

    h = mm(20, 90)
    if family == "box":
        return box_spec(name, mm(15, 45), mm(15, 45), h)
    if family == "rounded_prism":
        return box_spec(name, mm(18, 45), mm(18, 45), h, round_edges=mm(2, 6))
    if family == "regular_prism":
        n = int(rng.choice([6, 8]))
        width = mm(18, 42)  # across flats
        side = width * math.tan(math.pi / n)
        return _build(name, regular_prism_shape(n, side, h, None))
    if family == "irregular_prism":
        w = mm(18, 42)
        x0, x1 = -mm(5, 20), mm(5, 20)
        x2, x3 = -mm(5, 20), mm(5, 20)
        bulge_r, bulge_l = mm(1, 8), mm(1, 8)
        ring = [
            (x0, -w / 2),
            (x1, -w / 2),
            (max(x1, x3) + bulge_r, 0.0),
            (x3, w / 2),
            (x2, w / 2),
            (min(x0, x2) - bulge_l, 0.0),
        ]
        return _build(name, _ring_shape(np.array(ring), h))
    if family == "truncated_triangle":
        return _build(name, _ring_shape(truncated_triangle_ring(
            mm(40, 50), (mm(3, 15), mm(3, 15), mm(3, 15))), h))
    if family == "scanned":
        if rng.uniform() < 0.5:
            size = (mm(15, 45), mm(15, 45), h)
            return scanned_spec(name, box_cloud(size, rng, 0.1, 2e-5))
        width = mm(18, 42)
        ring = _regular_ring(6, width * math.tan(math.pi / 6))
        return scanned_spec(name, prism_cloud(ring, h, rng, 0.1, 2e-5))
    raise VftwinError(f"unknown family {family!r}")


def truncated_triangle_ring(side: float, cuts: tuple[float, float, float]) -> np.ndarray:
    """The cross-section (counter-clockwise, m) of an equilateral triangle of `side` with
    corner i cut `cuts[i]` along both its edges: each cut is parallel to the opposite edge,
    so three parallel pairs, of widths side sqrt(3)/2 - cut sqrt(3)/2 and lengths cut against
    side - the other two cuts."""
    r = side / math.sqrt(3.0)  # circumradius
    corners = [np.array([r * math.cos(a), r * math.sin(a)])
               for a in (math.pi / 2, math.pi / 2 + 2 * math.pi / 3,
                         math.pi / 2 + 4 * math.pi / 3)]
    ring = []
    for i, p in enumerate(corners):
        prev, nxt = corners[i - 1], corners[(i + 1) % 3]
        ring.append(p + cuts[i] * (prev - p) / side)
        ring.append(p + cuts[i] * (nxt - p) / side)
    return np.array(ring)


def _regular_ring(n: int, side: float) -> np.ndarray:
    from vftwin.authoring import shapes

    return shapes.regular_polygon(n, side)


def _ring_shape(ring: np.ndarray, h: float) -> Any:
    from vftwin.authoring.build import prism_shape

    return prism_shape(ring, h, None, {"kind": "prism"})


def random_tasks(
    spec: dict[str, Any], n: int, rng: np.random.Generator, hand: Hand
) -> dict[str, Any]:
    """`n` random tasks on a prism-like object: start on a random pair of parallel side faces
    at random (off-lattice) d and z, goals on the faces 0-2 rotations away."""
    from vftwin.planner.api import check_start

    obj = object_from_spec(json.loads(json.dumps(spec)))
    sides = [f for f in side_faces(obj) if obj.opposite_face(f) is not None]
    z_lo, z_hi = obj.extent(AXIS)
    out = spec
    made = tries = 0
    while made < n and tries < 40 * n:
        tries += 1
        left = str(rng.choice(sides))
        distal = unit(np.cross(obj.faces[left].normal, AXIS)) * float(rng.choice([-1.0, 1.0]))
        d = (float(rng.uniform(0.035, 0.115)), float(rng.uniform(0.035, 0.115)))
        z = float(rng.uniform(-0.4, 0.4)) * (z_hi - z_lo) - float(
            obj.faces[left].centroid @ AXIS
        )
        k = int(rng.integers(0, 3)) * int(rng.choice([-1, 1]))
        i = sides.index(left)
        target = sides[(i + k) % len(sides)]
        opp = obj.opposite_face(target)
        goals = {}
        t_pad = z + float(obj.faces[left].centroid @ AXIS)  # the pads keep their height
        for j, f in enumerate((target, opp)):
            kind = rng.uniform()
            if kind < 0.4:  # the whole height of the face
                tl = (z_lo - 1.0, z_hi + 1.0)
            elif kind < 0.8:  # a band around the pads' height, off-centre
                half = 0.015 + float(rng.uniform(0.0, 0.015))
                off = float(rng.uniform(-0.012, 0.012))
                tl = (t_pad + off - half, t_pad + off + half)
            else:  # anywhere
                tspan = (z_hi - z_lo) * float(rng.uniform(0.5, 1.0))
                t0 = z_lo + float(rng.uniform(0, (z_hi - z_lo) - tspan))
                tl = (t0, t0 + tspan)
            sf = (0.0, 1.0 if rng.uniform() < 0.7 else float(rng.uniform(0.75, 1.0)))
            poly = face_box_region(obj, f, sf, tl)
            if poly is None:
                break
            goals[f"t{made}_g{j}"] = (f, poly)
        if len(goals) < 2:
            continue
        try:
            new = add_task(out, str(made + 1), left, distal, d, z, goals)
            model = object_from_spec(json.loads(json.dumps(new)))
            check_start(model, model.tasks[str(made + 1)].start, hand.name)
        except VftwinError:
            continue
        out = new
        made += 1
    return out


def random_specs(n_obj: int, tasks: list[int], rng: np.random.Generator, hand: Hand,
                 families: Sequence[str] | None = None,
                 log: Callable[[str], None] | None = None) -> list[tuple[str, dict[str, Any]]]:
    """(family, object spec with `tasks[i]` random tasks) of `n_obj` random objects, the
    families drawn in turn (default FAMILIES); an unlucky draw (no usable grasp, too few
    tasks) is drawn again, up to 20 times. tools/bench_planner.py --random and
    tools/feasibility_atlas.py --random draw their objects here."""
    fams = tuple(families or FAMILIES)
    objects = []
    for i in range(n_obj):
        fam = fams[i % len(fams)]
        spec: dict[str, Any] = {}
        for _ in range(20):
            try:
                spec = random_object(f"r{i:03d}_{fam}", fam, rng)
                spec = random_tasks(spec, tasks[i], rng, hand)
            except Exception as e:  # an unlucky draw (no usable grasp): draw again
                if log:
                    log(f"  object {i} ({fam}): {type(e).__name__}: {e}; drawing again")
                continue
            if len(spec.get("tasks", {})) == tasks[i]:
                break
        objects.append((fam, spec))
        if log:
            log(f"object {i + 1}/{n_obj}: {spec.get('name')} ({len(spec.get('faces', {}))} "
                f"faces, {len(spec.get('tasks', {}))} tasks)")
    return objects


# -- objects the catalog does not ship, with tasks ------------------------------------------
OFF_LATTICE_D = 0.0937  # m: a start no 5 mm lattice counted from an edge contains


def with_untuned_tasks(spec: dict[str, Any]) -> dict[str, Any]:
    """The task set of issue 14's objects. "full": goals the whole neighbouring faces;
    "upper": their upper parts (pads 35 mm or less above the table cannot move there);
    "offgrid": full faces from an off-lattice start; "high": goals on the upper parts, pads
    high enough to move there; "low": goals on the lower parts, one move down; "mid": one
    move up; "around": a start from which five ccw rotations (slides between) are feasible."""
    spec = neighbour_task(spec, "high", z=0.0153, t_lim=(0.005, 1.0))
    spec = neighbour_task(spec, "low", z=0.0153, t_lim=(-1.0, 0.026))
    spec = neighbour_task(spec, "mid", z=0.01, t_lim=(0.0, 1.0))
    spec = neighbour_task(spec, "around", d=(0.0401, 0.0605))
    spec = neighbour_task(spec, "full")
    spec = neighbour_task(spec, "upper", t_lim=(0.0, 1.0))
    return neighbour_task(spec, "offgrid", d=OFF_LATTICE_D)


def untuned_specs() -> list[dict[str, Any]]:
    """Objects nobody tuned the planner or the twin for, each with `with_untuned_tasks`: an
    octagonal prism (side 12 mm, 70 mm tall), a 30 x 40 x 60 mm box from a noisy scan (faces
    tilted ~0.1 degrees), the exact box of that size, a box of another size (25 x 35 x 55 mm)
    and a 45 mm cube."""
    return [
        with_untuned_tasks(s)
        for s in (
            octagonal_prism_spec("octagon"),
            scanned_box_spec("scanned_box"),
            box_spec("exact_box", 0.03, 0.04, 0.06),
            box_spec("box_25x35x55", 0.025, 0.035, 0.055),
            box_spec("cube_45", 0.045, 0.045, 0.045),
        )
    ]
