"""Import a published task set whose goals are object-frame polygons (paper_tasks.json format).

Each goal polygon becomes a region `goal<set>_f<face>` on the face its points lie on (found by
geometry, as `regions add --points3d` does); each task gets its start grasp (face ids mapped from
the file's faces to the catalog's by their normals), its goal set's regions and the file's
`reference`. Everything is computed and validated before anything is written.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vftwin.authoring.edit import add_generated_regions, add_task, in_face_plane
from vftwin.authoring.regions3d import POINTS3D_TOL, region_from_points3d, same_region
from vftwin.authoring.store import read_spec
from vftwin.errors import InputError, VftwinError
from vftwin.model.catalog import Catalog
from vftwin.model.geometry import unit
from vftwin.model.objects import ObjectModel, StartGrasp, object_from_spec
from vftwin.storage import read_json

TASK_SET_SCHEMA = "vftwin-paper-tasks/1"


@dataclass
class ObjectImport:
    name: str
    folder: Path
    spec: dict[str, Any]
    regions_added: list[str] = field(default_factory=list)
    regions_kept: list[str] = field(default_factory=list)
    tasks_added: list[str] = field(default_factory=list)
    tasks_kept: list[str] = field(default_factory=list)

    @property
    def changed(self) -> bool:
        return bool(self.regions_added or self.tasks_added)


def _face_map(obj: ObjectModel, faces: dict[str, Any] | None, where: str) -> dict[str, str]:
    """File face id -> catalog face id, by outward normal (identity when the file has none)."""
    if not faces:
        return {f: f for f in obj.faces}
    out = {}
    for fid, fs in faces.items():
        try:
            n = unit(np.array(fs["normal"], dtype=float))
        except (KeyError, TypeError, ValueError):
            raise InputError("needs a 'normal' [x, y, z]", f"{where}.faces.{fid}") from None
        match = obj.face_with_normal(n, 1e-6)
        if match is None:
            raise InputError(
                f"no face of the catalog's {obj.name} has the normal {n.round(6).tolist()}",
                f"{where}.faces.{fid}",
            )
        out[str(fid)] = match
    return out


def _same_task(old: dict[str, Any], new: dict[str, Any]) -> bool:
    a, b = old.get("start", {}), new["start"]
    return sorted(old.get("goals", [])) == sorted(new["goals"]) and all(
        np.allclose(np.atleast_1d(a.get(k, np.nan)).astype(float), np.atleast_1d(b[k]), atol=1e-9)
        if k != "left_face" and k != "right_face"
        else str(a.get(k)) == str(b[k])
        for k in b
    )


def _import_object(
    cat: Catalog,
    name: str,
    entry: dict[str, Any],
    tasks: list[dict[str, Any]],
    src: str,
    hand: str,
    tol: float,
    replace: bool,
) -> ObjectImport:
    where = f"{src}: objects.{name}"
    obj = cat.load(name)
    assert obj.folder is not None
    spec = read_spec(obj.folder)
    fmap = _face_map(obj, entry.get("faces"), where)
    imp = ObjectImport(name, obj.folder, spec)
    set_regions: dict[str, list[str]] = {}
    new_regions = []
    goal_sets = entry.get("goal_sets")
    if not isinstance(goal_sets, dict) or not goal_sets:
        raise InputError("needs 'goal_sets': {set: {face: [[x, y, z], ...]}}", where)
    for gset, per_face in goal_sets.items():
        if not isinstance(per_face, dict):
            raise InputError("expected {face: [[x, y, z], ...]}", f"{where}.goal_sets.{gset}")
        for key, pts in per_face.items():
            w = f"{where}.goal_sets.{gset}.{key}"
            try:
                arr = np.array(pts, dtype=float)
            except (TypeError, ValueError):
                raise InputError("expected a list of [x, y, z] points (m)", w) from None
            if arr.ndim != 2 or arr.shape[1] != 3 or len(arr) < 3:
                raise InputError("expected at least 3 points [x, y, z] (m)", w)
            fp = region_from_points3d(obj, arr, tol, w)
            rname = f"goal{gset}_f{fp.face}"
            set_regions.setdefault(str(gset), []).append(rname)
            old = obj.regions.get(rname)
            if old is not None and old.face == fp.face and same_region(old.polygon, fp.polygon):
                imp.regions_kept.append(rname)
                continue
            if old is not None and not replace:
                raise InputError(
                    f"region {rname} already exists on {name} and differs; pass --force to "
                    "replace it",
                    w,
                )
            new_regions.append((rname, fp.face, fp.polygon))
    spec = add_generated_regions(obj, spec, new_regions, replace=True, what=where)
    imp.regions_added = [n for n, _, _ in new_regions]
    model = object_from_spec(copy.deepcopy(spec), obj.folder)
    for t in tasks:
        tid = str(t.get("id", ""))
        w = f"{src}: task {tid or '?'}"
        tname = tid.split("/", 1)[1] if "/" in tid else tid
        try:
            st = t["start"]
            left = fmap[str(st["left"]["face"])]
            right = fmap[str(st["right"]["face"])]
            distal = ",".join(repr(float(x)) for x in st["left"]["distal"])
            d_left, d_right, z = (float(st[k]) for k in ("d_left", "d_right", "z"))
            goals = set_regions[str(t["goal_set"])]
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"malformed task entry ({e!r} missing or wrong)", w) from None
        start = StartGrasp(left, right, in_face_plane(model, left, distal), d_left, d_right, z)
        if model.opposite_face(left) != right:
            raise InputError(f"faces {left} and {right} are not a parallel grasp pair", w)
        old = spec.get("tasks", {}).get(tname)
        goals = sorted(goals)
        try:
            probe = add_task(model, spec, tname, start, goals, hand, replace=True)
        except VftwinError as e:  # the same error, saying which entry of the file it is
            raise type(e)(str(e), w) from None
        entry_new = probe["tasks"][tname]
        if old is not None and _same_task(old, entry_new):
            imp.tasks_kept.append(tname)
            continue
        if old is not None and not replace:
            raise InputError(
                f"task {name}/{tname} already exists and differs; pass --force to replace it", w
            )
        if t.get("reference") is not None:
            entry_new["reference"] = copy.deepcopy(t["reference"])
        spec = probe
        imp.tasks_added.append(tname)
    imp.spec = spec
    return imp


def plan_import(
    cat: Catalog,
    path: Path,
    only: list[str] | None = None,
    hand: str = "reference",
    tol: float = POINTS3D_TOL,
    replace: bool = False,
) -> list[ObjectImport]:
    """Every object's new spec (nothing written); InputError/NotFoundError on bad input."""
    doc = read_json(path, "task set")
    src = str(path)
    if not isinstance(doc, dict) or doc.get("schema") != TASK_SET_SCHEMA:
        raise InputError(f"expected a JSON object with schema {TASK_SET_SCHEMA!r}", src)
    objects = doc.get("objects")
    tasks = doc.get("tasks", [])
    if not isinstance(objects, dict) or not isinstance(tasks, list):
        raise InputError("needs 'objects' (a mapping) and 'tasks' (a list)", src)
    names = list(objects)
    if only:
        missing = [n for n in only if n not in objects]
        if missing:
            raise InputError(
                f"object(s) {', '.join(missing)} not in the file (it has {', '.join(names)})", src
            )
        names = [n for n in names if n in only]
    out = []
    for name in names:
        mine = [t for t in tasks if isinstance(t, dict) and t.get("object") == name]
        out.append(_import_object(cat, name, objects[name], mine, src, hand, tol, replace))
    return out
