"""Which version of an object a plan, a trial or a measured state belongs to.

A plan carries its object's file (`object_spec`), so the twin runs what was planned even after
the catalog's object is edited. What makes two versions different is what the planner and the
twin use: the shape, mass, inertia, friction and faces, and the regions a plan's goals name.
Names, descriptions, previews and the object's other tasks are not (adding a task to an object
leaves its plans current).

`object_digest` names a version in 16 hex digits (measured states carry it, so a state from
another object, or from an older version of this one, is refused by name); `object_changes`
says in words what differs between two versions (`vftwin simulate` warns with it).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

PHYSICAL_KEYS = ("shape", "mass", "center_of_mass", "inertia", "friction", "faces")
DIGEST_HEX = 16


def _plain(value: Any) -> Any:
    """Numbers as floats (a file's `1` and a record's `1.0` are one value), tuples as lists."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _canonical(value: Any) -> str:
    return json.dumps(_plain(value), sort_keys=True, separators=(",", ":"), allow_nan=False)


def object_digest(spec: Mapping[str, Any]) -> str:
    """The digest of an object file's physical content (PHYSICAL_KEYS)."""
    body = _canonical({k: spec.get(k) for k in PHYSICAL_KEYS})
    return hashlib.sha256(body.encode()).hexdigest()[:DIGEST_HEX]


def object_changes(planned: Mapping[str, Any], current: Mapping[str, Any],
                   regions: Sequence[str] = ()) -> list[str]:
    """What differs between two versions of an object file, in words ('mass 0.052 -> 0.1',
    'faces', 'region goal_a removed'): the physical keys and the named `regions`."""
    out: list[str] = []
    for k in PHYSICAL_KEYS:
        a, b = planned.get(k), current.get(k)
        if _canonical(a) == _canonical(b):
            continue
        if isinstance(a, (int, float)) and isinstance(b, (int, float)):
            out.append(f"{k} {a:g} -> {b:g}")
        else:
            out.append(k)
    old, new = planned.get("regions") or {}, current.get("regions") or {}
    for r in regions:
        if r in old and r not in new:
            out.append(f"region {r} removed")
        elif _canonical(old.get(r)) != _canonical(new.get(r)):
            out.append(f"region {r}")
    return out


def catalog_changes(plan_doc: Mapping[str, Any],
                    catalog_dirs: Sequence[Path | str] | None = None) -> list[str] | None:
    """How the catalog's object of a plan (a plan file's JSON) differs from the copy the plan
    carries; None when the catalog has no object of that name (nothing to compare)."""
    from vftwin.model.catalog import Catalog
    from vftwin.storage import read_json

    name, spec = plan_doc.get("object"), plan_doc.get("object_spec")
    if not isinstance(name, str) or not isinstance(spec, Mapping):
        return None
    path = Catalog(catalog_dirs, must_exist=False).locate(name)
    if path is None:
        return None
    current = read_json(path, "object file")
    if not isinstance(current, Mapping):
        return None
    goals = [g for g in plan_doc.get("goals") or [] if isinstance(g, str)]
    return object_changes(spec, current, goals)
