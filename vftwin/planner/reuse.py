"""What planning reuses between plans: everything that depends only on the object, the hand
and the model is built once per process and shared, keyed by content (not by name).

* `catalog_task`, `hand`: the parsed object and hand files, keyed by the files' bytes.
* `grasp_space`: the grasps of an object by a hand with their cached contact regions,
  rotations and pivot landings, keyed by the object's faces and the hand file's content.
* `task_tables`: goal overlaps and goal boxes, keyed by that and the goal regions.
* `heuristic_tables`: a heuristic's prepared tables (unfold's belts, walks and pivot
  landings), keyed by all of the above, the lattice, the costs and the constraints.

Each table is a bounded LRU, so a benchmark over hundreds of objects does not grow without
limit. A plan says what it reused in `stats["reused"]`; `time_s` counts everything else.
Changing a file changes its content key, so a cache can never serve a stale object or hand.
"""

from __future__ import annotations

import hashlib
import json
from collections import OrderedDict
from collections.abc import Callable, Hashable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy.ma  # noqa: F401  (np.unique imports it on first use: start-up, not planning)

from vftwin.model.catalog import Catalog, check_name
from vftwin.model.grasp import GraspSpace
from vftwin.model.hand import HANDS_DIR, Hand, load_hand
from vftwin.model.objects import ObjectModel, Region, Task, load_object_file
from vftwin.storage import max_file_bytes

T = TypeVar("T")


class LRU:
    """A small least-recently-used map."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.data: OrderedDict[Hashable, Any] = OrderedDict()

    def get_or_make(self, key: Hashable, make: Callable[[], T]) -> tuple[T, bool]:
        if key in self.data:
            self.data.move_to_end(key)
            return self.data[key], True
        v = make()
        self.data[key] = v
        if len(self.data) > self.size:
            self.data.popitem(last=False)
        return v, False

    def clear(self) -> None:
        self.data.clear()


OBJECTS = LRU(64)
HANDS = LRU(8)
SPACES = LRU(16)
TASK_TABLES = LRU(32)
HEURISTICS = LRU(16)


def _digest(x: Any) -> str:
    return hashlib.sha1(json.dumps(x, sort_keys=True, default=str).encode()).hexdigest()


def object_key(obj: ObjectModel) -> str:
    """The content key of an object's geometry (its faces), computed once per model."""
    k = getattr(obj, "_vftwin_content_key", None)
    if k is None:
        faces = {fid: (f.normal.round(12).tolist(), f.vertices.round(12).tolist())
                 for fid, f in obj.faces.items()}
        k = _digest(faces)
        obj._vftwin_content_key = k  # type: ignore[attr-defined]
    return k


def hand_key(hand: Hand) -> str:
    return _digest(hand.spec or hand.__dict__)


def goals_key(goals: list[Region]) -> str:
    return _digest([(g.name, g.face, list(g.polygon.exterior.coords)) for g in goals])


def grasp_space(obj: ObjectModel, hand: Hand) -> tuple[GraspSpace, bool]:
    return SPACES.get_or_make((object_key(obj), hand_key(hand)), lambda: GraspSpace(obj, hand))


def catalog_task(
    task_id: str, catalog_dirs: Sequence[Path | str] | None = None
) -> tuple[ObjectModel, Task, bool]:
    """(object, task, reused) of a catalog task; the parsed object is kept per file content,
    so an edited object.json is parsed again and an unchanged one is not."""
    cat = Catalog(catalog_dirs)
    if "/" not in task_id:
        obj, task = cat.task(task_id)  # the catalog's own error
        return obj, task, False
    oname, tname = task_id.split("/", 1)
    check_name(oname, "object name")  # names, never paths (before any file is touched)
    check_name(tname, "task name")
    f = cat.locate(oname)
    if f is None:
        obj, task = cat.task(task_id)  # the catalog's own error for what is missing
        return obj, task, False
    data = f.read_bytes()
    if len(data) > max_file_bytes():
        obj, task = cat.task(task_id)  # the catalog's own error names the size limit
        return obj, task, False
    key = (hashlib.sha1(data).hexdigest(), str(f.parent))
    obj, again = OBJECTS.get_or_make(key, lambda: load_object_file(f))
    return obj, obj.task(tname), again


def hand(name_or_path: str = "reference") -> tuple[Hand, bool]:
    """A hand file, parsed once per content (vftwin.model.hand.load_hand for the rules)."""
    p = Path(name_or_path)
    if not p.suffix:
        p = HANDS_DIR / f"{name_or_path}.json"
    if not p.is_file():
        return load_hand(name_or_path), False  # its error
    return HANDS.get_or_make(
        hashlib.sha1(p.read_bytes()).hexdigest(), lambda: load_hand(name_or_path)
    )


def clear() -> None:
    """Forget everything (tests, benchmarks of cold planning)."""
    for c in (OBJECTS, HANDS, SPACES, TASK_TABLES, HEURISTICS):
        c.clear()
