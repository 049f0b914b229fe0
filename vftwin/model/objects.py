"""Convex objects with named regions and tasks, loaded from and validated against object.json."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Polygon

from vftwin.errors import InputError
from vftwin.model.face_rules import opposite_within_tol, start_face_reason
from vftwin.model.geometry import Face, convex_polygon, key, unique_rows, unit
from vftwin.schemas.base import NAME_RE  # noqa: F401 (re-exported)
from vftwin.schemas.object import OBJECT_SCHEMA, ObjectFile  # noqa: F401
from vftwin.schemas.validate import parse
from vftwin.storage import read_json

REGION_TOL = 1e-6  # m: how far a region vertex may stick out of its face


@dataclass(frozen=True)
class Region:
    name: str
    face: str
    polygon: Polygon  # face frame


@dataclass(frozen=True)
class StartGrasp:
    left_face: str
    right_face: str
    distal: tuple[float, float, float]
    d_left: float
    d_right: float
    z: float


@dataclass(frozen=True)
class Task:
    object: str
    name: str
    start: StartGrasp
    goals: tuple[str, ...]
    reference: dict[str, Any] | None = None

    @property
    def id(self) -> str:
        return f"{self.object}/{self.name}"


@dataclass(eq=False)
class ObjectModel:
    name: str
    faces: dict[str, Face]
    regions: dict[str, Region] = field(default_factory=dict)
    tasks: dict[str, Task] = field(default_factory=dict)
    mass: float = 0.05
    friction: float = 1.0
    shape: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    mesh: str | None = None
    folder: Path | None = None
    spec: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        verts = np.vstack([f.vertices for f in self.faces.values()])
        self.vertices = unique_rows(np.round(verts, 9))
        self.centroid = self.vertices.mean(axis=0)
        self._check_closed_convex()

    @cached_property
    def adjacency(self) -> dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]:
        """face id -> {neighbour id: shared edge (a, b)}: derived from the faces when first
        asked for (the unfolding heuristic's making, authoring; not a plan read from the disk
        cache), so neither pickles nor the disk cache store it."""
        return self._adjacency()

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "adjacency"}

    # -- geometry -----------------------------------------------------------------------
    def _adjacency(self) -> dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]:
        """face id -> {neighbour id: shared edge (a, b)}."""
        edges: dict[frozenset, list[tuple[str, np.ndarray, np.ndarray]]] = {}
        for fid, f in self.faces.items():
            for a, b in f.edges():
                k = frozenset([key(a, 7), key(b, 7)])
                edges.setdefault(k, []).append((fid, a, b))
        adj: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {fid: {} for fid in self.faces}
        for owners in edges.values():
            if len(owners) == 2:
                (f1, a, b), (f2, _, _) = owners
                adj[f1][f2] = (a, b)
                adj[f2][f1] = (a, b)
        return adj

    def _check_closed_convex(self) -> None:
        where = f"object {self.name}"
        for fid, f in self.faces.items():
            d = (self.vertices - f.centroid) @ f.normal
            if d.max() > 1e-6:
                raise InputError(
                    f"face {fid}: not convex or normal points inward "
                    f"(a vertex lies {d.max() * 1e3:.3f} mm outside its plane)",
                    where,
                )
        open_faces = [
            fid for fid, f in self.faces.items() if len(self.adjacency[fid]) < len(f.vertices)
        ]
        if open_faces:
            raise InputError(
                f"faces {', '.join(open_faces)} do not share all their edges: the surface is not "
                "closed (every edge must belong to exactly two faces)",
                where,
            )

    def extent(self, direction: np.ndarray) -> tuple[float, float]:
        s = self.vertices @ unit(direction)
        return float(s.min()), float(s.max())

    def opposite_face(self, face_id: str) -> str | None:
        n = self.faces[face_id].normal
        for fid, f in self.faces.items():
            if float(f.normal @ n) < -1 + 1e-6:
                return fid
        return None

    def parallel_pairs(self) -> list[tuple[str, str]]:
        pairs = []
        for fid in self.faces:
            o = self.opposite_face(fid)
            if o is not None and (o, fid) not in pairs:
                pairs.append((fid, o))
        return pairs

    def face_with_normal(self, normal: np.ndarray, tol: float = 1e-6) -> str | None:
        for fid, f in self.faces.items():
            if float(f.normal @ normal) > 1 - tol:
                return fid
        return None

    def region_3d(self, region: Region) -> np.ndarray:
        return self.faces[region.face].to_3d(np.asarray(region.polygon.exterior.coords[:-1]))

    @property
    def volume(self) -> float:
        return float(
            sum(
                f.area * float((f.centroid - self.centroid) @ f.normal) for f in self.faces.values()
            )
            / 3.0
        )

    def task(self, name: str) -> Task:
        from vftwin.errors import NotFoundError

        if name not in self.tasks:
            raise NotFoundError(
                f"no task {name!r} on object {self.name} (tasks: {', '.join(self.tasks) or 'none'})"
            )
        return self.tasks[name]


# -- loading ---------------------------------------------------------------------------
def _num_list(v: Any, n: int | None, where: str) -> list[float]:
    if not isinstance(v, (list, tuple)) or (n is not None and len(v) != n):
        raise InputError(f"expected a list of {n or 'some'} numbers, got {v!r}", where)
    try:
        return [float(x) for x in v]
    except (TypeError, ValueError):
        raise InputError(f"expected numbers, got {v!r}", where) from None


def region_polygon(face: Face, pts: list[list[float]], where: str) -> Polygon:
    """Validate a region polygon (face frame) and return it counter-clockwise."""
    arr = np.array([_num_list(p, 2, where) for p in pts], dtype=float)
    if not np.isfinite(arr).all():
        raise InputError("region polygon coordinates must be finite numbers of metres", where)
    if len(arr) < 3:
        raise InputError("a region polygon needs at least 3 vertices", where)
    poly = convex_polygon(arr, "region polygon", "empty or self-intersecting", where)
    if not poly.exterior.is_ccw:
        poly = Polygon(arr[::-1])
    outside = poly.difference(face.polygon).area
    if outside > REGION_TOL * max(poly.length, 1e-9):
        raise InputError(
            f"region polygon is not inside face {face.id} "
            f"({outside * 1e6:.2f} mm² of it lies off the face)",
            where,
        )
    return poly


def object_from_spec(spec: Any, folder: Path | None = None, where: str | None = None
                     ) -> ObjectModel:
    """Validate an object.json document (schema, then geometry) and build the model."""
    src = where or (str(folder / "object.json") if folder else "object spec")
    rec = parse(ObjectFile, spec, src)
    return object_from_record(rec, spec, folder, src)


def object_from_record(rec: ObjectFile, spec: dict[str, Any], folder: Path | None,
                       src: str) -> ObjectModel:
    """The model of a validated object record: the geometric checks a schema cannot make
    (closed, convex faces; regions inside their faces; tasks naming existing faces and goals)."""
    faces: dict[str, Face] = {}
    for fid, fs in rec.faces.items():
        try:
            faces[fid] = Face(fid, np.array(fs.normal), np.array(fs.vertices))
        except InputError as e:
            raise InputError(str(e), f"{src}: faces.{fid}") from None
    try:
        obj = ObjectModel(
            name=rec.name,
            faces=faces,
            mass=rec.mass,
            friction=rec.friction,
            shape=dict(spec.get("shape") or {}),
            description=rec.description,
            mesh=rec.mesh,
            folder=folder,
            spec=spec,
        )
    except InputError as e:
        raise InputError(str(e).removeprefix(f"object {rec.name}: "), src) from None
    for rname, rs in rec.regions.items():
        w = f"{src}: regions.{rname}"
        if rs.face not in faces:
            raise InputError(f"face {rs.face!r} does not exist (faces: {', '.join(faces)})", w)
        poly = region_polygon(faces[rs.face], rs.polygon, w)
        obj.regions[rname] = Region(rname, rs.face, poly)
    for tname, ts in rec.tasks.items():
        w = f"{src}: tasks.{tname}"
        st = ts.start
        for k in ("left_face", "right_face"):
            fid = getattr(st, k)
            if fid is not None and fid not in faces:
                raise InputError(f"face {fid!r} does not exist (faces: {', '.join(faces)})",
                                 f"{w}.start.{k}")
        # the distal in the left face, the right face the opposite one: the rules every
        # reader of a start applies (vftwin/model/start_checks.py)
        bad = start_face_reason(obj, st.left_face, st.right_face, st.distal)
        if bad is not None:
            raise InputError(bad[1], f"{w}.start.{bad[0]}")
        rf = st.right_face if st.right_face is not None else opposite_within_tol(obj,
                                                                                 st.left_face)
        assert rf is not None  # start_face_reason says when there is none
        distal = (st.distal[0], st.distal[1], st.distal[2])
        start = StartGrasp(st.left_face, rf, distal, st.d_left, st.d_right, st.z)
        for g in ts.goals:
            if g not in obj.regions:
                raise InputError(f"goal region {g!r} is not defined in 'regions'", f"{w}.goals")
        obj.tasks[tname] = Task(rec.name, tname, start, tuple(ts.goals), ts.reference)
    return obj


def load_object_file(path: Path) -> ObjectModel:
    return object_from_spec(read_json(path, "object file"), path.parent, str(path))
