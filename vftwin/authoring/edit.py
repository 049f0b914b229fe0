"""Regions and tasks on an object's spec: validated edits of object.json content."""

from __future__ import annotations

import copy
import re
from typing import Any

import numpy as np

from vftwin.authoring.contact import check_start_geometry
from vftwin.authoring.shapes import parse_points_2d
from vftwin.errors import InputError, NotFoundError
from vftwin.model.objects import ObjectModel, StartGrasp, object_from_spec, region_polygon

DISTAL_SNAP = 1e-3  # |cos| to the face normal below which --distal is projected into the face
ITEM_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_\-]*$")


def _check_name(name: str, what: str) -> None:
    if not ITEM_NAME_RE.match(name):
        raise InputError(f"{what} name {name!r} must be letters, digits, _ and - (no /)")


def rect_polygon(u0: float, v0: float, u1: float, v1: float) -> list[list[float]]:
    return [[u0, v0], [u1, v0], [u1, v1], [u0, v1]]


def region_points(rect: tuple[float, ...] | None, polygon: str | None) -> list[list[float]]:
    if (rect is None) == (polygon is None):
        raise InputError("give exactly one of --rect U0 V0 U1 V1 or --polygon 'u,v ...'")
    if rect is not None:
        u0, v0, u1, v1 = (float(x) for x in rect)
        if u0 == u1 or v0 == v1:
            raise InputError("the rectangle is empty (U0 = U1 or V0 = V1)")
        return rect_polygon(min(u0, u1), min(v0, v1), max(u0, u1), max(v0, v1))
    return parse_points_2d(polygon or "", "--polygon").tolist()


def add_region(
    obj: ObjectModel,
    spec: dict[str, Any],
    name: str,
    face: str,
    points: list[list[float]],
    replace: bool = False,
) -> dict[str, Any]:
    """A copy of `spec` with the region added; raises InputError if it is unusable."""
    _check_name(name, "region")
    if face not in obj.faces:
        raise InputError(f"face {face!r} does not exist (faces: {', '.join(obj.faces)})")
    if name in obj.regions and not replace:
        raise InputError(f"region {name} already exists on {obj.name}; pass --force to replace it")
    from vftwin.units import check_coordinates

    check_coordinates((x for p in points for x in p), f"region {name}")
    poly = region_polygon(obj.faces[face], points, f"region {name}")
    new = copy.deepcopy(spec)
    coords = np.asarray(poly.exterior.coords[:-1])
    new.setdefault("regions", {})[name] = {
        "face": face,
        "polygon": [
            [float(round(float(u), 9)) + 0.0, float(round(float(v), 9)) + 0.0] for u, v in coords
        ],
    }
    return new


def remove_region(obj: ObjectModel, spec: dict[str, Any], name: str) -> dict[str, Any]:
    if name not in obj.regions:
        raise NotFoundError(
            f"no region {name!r} on {obj.name} (regions: {', '.join(obj.regions) or 'none'})"
        )
    users = [t.name for t in obj.tasks.values() if name in t.goals]
    if users:
        first = users[0]
        raise InputError(
            f"region {name} is a goal of task(s) {', '.join(users)}: remove them first "
            f"(`vftwin tasks remove {obj.name}/{first}`) or give them other goals "
            f"(`vftwin tasks add {obj.name} {first} ... --goal OTHER --force`), then remove "
            "the region"
        )
    new = copy.deepcopy(spec)
    del new["regions"][name]
    return new


def parse_vector(text: str, what: str) -> tuple[float, float, float]:
    parts = text.replace(",", " ").split()
    try:
        v = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{what}: expected 'x,y,z', got {text!r}") from None
    if len(v) != 3 or not np.isfinite(v).all():
        raise InputError(f"{what}: expected three numbers 'x,y,z', got {text!r}")
    return v  # type: ignore[return-value]


def make_start(
    obj: ObjectModel, left_face: str, distal: str, d_left: float, d_right: float, z: float
) -> StartGrasp:
    """A start grasp on `left_face` and the parallel face opposite it."""
    from vftwin.units import check_offset

    for what, value in (("--d-left", d_left), ("--d-right", d_right), ("--z", z)):
        check_offset(value, what)  # 100 for 0.1 m: the mm slip named
    if left_face not in obj.faces:
        raise InputError(
            f"--left-face {left_face!r} does not exist (faces: {', '.join(obj.faces)})"
        )
    right = obj.opposite_face(left_face)
    if right is None:
        pairs = ", ".join(f"{a}-{b}" for a, b in obj.parallel_pairs())
        raise InputError(
            f"face {left_face} has no parallel face with the opposing normal, so the fingers "
            f"cannot hold it (grasp pairs: {pairs or 'none'})"
        )
    return StartGrasp(
        left_face,
        right,
        in_face_plane(obj, left_face, distal),
        float(d_left),
        float(d_right),
        float(z),
    )


def in_face_plane(obj: ObjectModel, face: str, distal: str) -> tuple[float, float, float]:
    """The --distal direction, unit, with a rounding-size component along the normal removed.

    Directions copied from `objects show --json` (rounded to 1e-9) are accepted; anything more
    than DISTAL_SNAP off the face plane is left for check_start_geometry to reject.
    """
    v = np.asarray(parse_vector(distal, "--distal"), dtype=float)
    if np.linalg.norm(v) < 1e-12:
        raise InputError("--distal must be a non-zero direction")
    v = v / np.linalg.norm(v)
    n = obj.faces[face].normal
    if abs(float(v @ n)) < DISTAL_SNAP:
        v = v - float(v @ n) * n
        v = v / np.linalg.norm(v)
    return tuple(float(round(float(x), 12)) + 0.0 for x in v)  # type: ignore[return-value]


def add_task(
    obj: ObjectModel,
    spec: dict[str, Any],
    name: str,
    start: StartGrasp,
    goals: list[str],
    hand_name: str = "reference",
    replace: bool = False,
) -> dict[str, Any]:
    """A copy of `spec` with the task added after the geometric and the planner's checks."""
    _check_name(name, "task")
    if name in obj.tasks and not replace:
        raise InputError(f"task {obj.name}/{name} already exists; pass --force to replace it")
    if not goals:
        raise InputError("a task needs at least one --goal REGION")
    missing = [g for g in goals if g not in obj.regions]
    if missing:
        raise InputError(
            f"goal region(s) {', '.join(missing)} not defined on {obj.name} "
            f"(regions: {', '.join(obj.regions) or 'none'}; add them with `vftwin regions add`)"
        )
    check_start_geometry(obj, start, hand_name)
    new = copy.deepcopy(spec)
    new.setdefault("tasks", {})[name] = {
        "start": {
            "left_face": start.left_face,
            "right_face": start.right_face,
            "distal": [float(x) + 0.0 for x in start.distal],
            "d_left": start.d_left,
            "d_right": start.d_right,
            "z": start.z,
        },
        "goals": list(dict.fromkeys(goals)),
    }
    model = object_from_spec(copy.deepcopy(new), obj.folder)
    planner_check(model, model.tasks[name].start, hand_name)
    return new


def goal_pair_problem(obj: ObjectModel, goals: list[str]) -> str | None:
    """Why no state can reach these goals, or None: the pads touch opposite faces and both
    contacts must end in a goal region, so the goals must cover both faces of an opposite pair."""
    faces = sorted({obj.regions[g].face for g in goals if g in obj.regions})
    if not faces or any(obj.opposite_face(f) in faces for f in faces):
        return None
    want = [o for f in faces if (o := obj.opposite_face(f)) is not None]
    return (f"the goal region(s) {', '.join(goals)} lie on face(s) {', '.join(faces)} only, and "
            "the pads touch opposite faces, so the two contacts can never both be in a goal: "
            "add a goal region on " + (f"face {' or '.join(want)}" if want else
                                       "a face opposite one of them"))


def planner_check(obj: ObjectModel, start: StartGrasp, hand_name: str) -> bool:
    """The planner's feasibility check (InfeasibleError with the reason); False if absent."""
    try:
        from vftwin.planner.api import check_start
    except ModuleNotFoundError as e:
        if e.name not in ("vftwin.planner", "vftwin.planner.api"):
            raise
        return False
    check_start(obj, start, hand_name)
    return True


def add_generated_regions(
    obj: ObjectModel,
    spec: dict[str, Any],
    regions: list[tuple[str, str, Any]],
    replace: bool = False,
    what: str = "",
) -> dict[str, Any]:
    """A copy of `spec` with generated regions (name, face, face-frame shapely polygon) added.

    Each is validated like a typed region (convex, on its face, non-empty) and must be at least
    a pad's footprint; either all are added or none.
    """
    from vftwin.authoring.regions3d import check_pad_footprint, polygon_coords

    names = [n for n, _, _ in regions]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(f"{what + ': ' if what else ''}region name(s) {', '.join(dup)} repeated")
    new = spec
    for name, face, poly in regions:
        if poly.is_empty:
            raise InputError(f"{what + ': ' if what else ''}region {name} on face {face} is empty")
        check_pad_footprint(name, poly, face, what)
        new = add_region(obj, new, name, face, polygon_coords(poly), replace)
    return new
