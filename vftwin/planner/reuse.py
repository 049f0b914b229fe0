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

The grasp space, goal tables and heuristic tables of an (object, hand) are also kept on disk
(vftwin/planner/disk_cache.py): loaded the first time a process meets the object, written
after a plan that built something new. What came from disk is named with a ":disk" suffix in
`stats["reused"]` ("grasp_space:disk", "goal_tables:disk", "heuristic:unfold:disk").
"""

from __future__ import annotations

import atexit
import dataclasses
import hashlib
import json
import math
import time
import uuid
from collections import OrderedDict
from collections.abc import Callable, Hashable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy.ma  # noqa: F401  (np.unique imports it on first use: start-up, not planning)

from vftwin.model.catalog import Catalog, check_name
from vftwin.model.grasp import GraspSpace
from vftwin.model.hand import HANDS_DIR, Hand, load_hand
from vftwin.model.objects import ObjectModel, Region, Task, load_object_file
from vftwin.planner import disk_cache
from vftwin.storage import max_file_bytes

if TYPE_CHECKING:
    from vftwin.planner.problem import Problem

T = TypeVar("T")


class LRU:
    """A small least-recently-used map."""

    def __init__(self, size: int, on_evict: Callable[[Hashable, Any], None] | None = None
                 ) -> None:
        self.size = size
        self.data: OrderedDict[Hashable, Any] = OrderedDict()
        self.on_evict = on_evict

    def get_or_make(self, key: Hashable, make: Callable[[], T]) -> tuple[T, bool]:
        if key in self.data:
            self.data.move_to_end(key)
            return self.data[key], True
        v = make()
        self.data[key] = v
        if len(self.data) > self.size:
            self.data.popitem(last=False)
        return v, False

    def get(self, key: Hashable) -> Any | None:
        if key in self.data:
            self.data.move_to_end(key)
            return self.data[key]
        return None

    def put(self, key: Hashable, v: Any) -> None:
        self.data[key] = v
        self.data.move_to_end(key)
        if len(self.data) > self.size:
            old = self.data.popitem(last=False)
            if self.on_evict is not None:
                self.on_evict(*old)

    def clear(self) -> None:
        self.data.clear()


OBJECTS = LRU(64)
HANDS = LRU(8)
SPACES = LRU(16)
TASK_TABLES = LRU(32)


def _keep_for_disk(hk: Hashable, h: Any) -> None:
    """A heuristic leaving memory: kept (bounded) until its object's disk cache file is next
    written, so the file holds it (pickled then, outside any plan's time)."""
    if disk_cache.enabled():
        EVICTED.put(hk, h)


EVICTED = LRU(32)
HEURISTICS = LRU(16, _keep_for_disk)
disk_cache.model_version()  # the model's source read once, at start-up (never timed)
DISK_HEURISTICS = LRU(64)  # heuristic key -> its pickled tables, read from disk, not yet used
FROM_DISK: set[Hashable] = set()  # TASK_TABLES keys read from disk and not yet used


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
    """The content key of a hand: its file and every value it holds, so a hand changed in
    code (`dataclasses.replace`, e.g. the atlas's hand with its limits lifted) never shares
    a grasp space, whose finger angles obey its hand's joint limits, with its file's hand."""
    k = hand.__dict__.get("_vftwin_content_key")
    if k is None:  # computed once per hand (frozen: its values never change)
        values = {f.name: getattr(hand, f.name) for f in dataclasses.fields(hand)
                  if f.name != "spec"}
        k = _digest([hand.spec, values])
        object.__setattr__(hand, "_vftwin_content_key", k)
    return k


def goals_key(goals: list[Region]) -> str:
    return _digest([(g.name, g.face, list(g.polygon.exterior.coords)) for g in goals])


def grasp_space(obj: ObjectModel, hand: Hand) -> tuple[GraspSpace, str | None]:
    """The grasp space of (object, hand) and where it came from: "grasp_space" (memory),
    "grasp_space:disk" or None (built now)."""
    k = (object_key(obj), hand_key(hand))
    space = SPACES.get(k)
    if space is not None:
        return space, "grasp_space"
    space, label = _from_disk(obj, hand, k), "grasp_space:disk"
    if space is None:
        space, label = GraspSpace(obj, hand), None
    SPACES.put(k, space)
    return space, label


def task_tables(key: tuple) -> tuple[dict, str | None]:
    """A task's goal tables (plain data: `overlap_data`, `goal_boxes`) and where they came
    from; the Problem adds its `overlap` function over them."""
    t = TASK_TABLES.get(key)
    if t is None:
        t = {"overlap_data": {}, "goal_boxes": {}}
        TASK_TABLES.put(key, t)
        return t, None
    if key in FROM_DISK:
        FROM_DISK.discard(key)
        return t, "goal_tables:disk"
    return t, "goal_tables"


def heuristic(name: str, problem: Problem, make: Callable[[], T]) -> tuple[T, str | None]:
    """A reusable heuristic's prepared function for this problem's reuse_key, and where it
    came from: "heuristic:NAME", "heuristic:NAME:disk" or None (made now)."""
    k = (name, problem.reuse_key)
    h = HEURISTICS.get(k)
    if h is not None:
        return h, f"heuristic:{name}"
    blob = DISK_HEURISTICS.data.pop(k, None)
    if blob is not None:
        try:
            h = disk_cache.loads(blob, {"problem": problem, "obj": problem.obj,
                                        "hand": problem.hand, "space": problem.space})
        except Exception:  # a corrupt entry: rebuilt
            h = None
        if h is not None:
            HEURISTICS.put(k, h)
            return h, f"heuristic:{name}:disk"
    h = make()
    HEURISTICS.put(k, h)
    return h, None


def _refs() -> dict[type, str]:
    from vftwin.planner.problem import Problem

    return {ObjectModel: "obj", Hand: "hand", Problem: "problem", GraspSpace: "space"}


def _from_disk(obj: ObjectModel, hand: Hand, k: tuple[str, str]) -> GraspSpace | None:
    if not disk_cache.enabled():
        return None
    b = disk_cache.read(disk_cache.file_key(*k), {"obj": obj, "hand": hand})
    try:
        space = b["space"]  # type: ignore[index]
        tables, heuristics = dict(b["tables"]), dict(b["heuristics"])  # type: ignore[index]
        if not isinstance(space, GraspSpace) or space.obj is not obj:
            return None
    except Exception:  # not a bundle of ours: ignored (and overwritten after the plan)
        return None
    # a new name for this instance's grasp numbering: the instance evicted from SPACES may
    # have written this file and still be held by tables in memory (a task's overlap
    # function, a heuristic) under the old token; those must never serve this instance,
    # whose grasps are numbered from the file on (grasps met after the load get ids the old
    # instance never had: an IndexError in a long-lived process, or wrong overlaps)
    old, space.token = space.token, uuid.uuid4().hex
    # entries of another shape (a file from another version of these keys) are skipped
    for tk, t in tables.items():
        if isinstance(tk, tuple) and len(tk) == 4 and tk[:2] == k and tk[3] == old:
            nk = (*tk[:3], space.token)
            TASK_TABLES.put(nk, t)
            FROM_DISK.add(nk)
    for hk, blob in heuristics.items():
        if not (isinstance(hk, tuple) and len(hk) == 2):
            continue
        name, rk = hk
        if isinstance(rk, tuple) and len(rk) > 3 and rk[3] == old:
            DISK_HEURISTICS.put((name, (*rk[:3], space.token, *rk[4:])), blob)
    return space


WRITE_INTERVAL_S = 1.0  # at most one write of a file per second; the rest at exit
_dirty: dict[tuple[str, str], tuple[ObjectModel, Hand]] = {}
_written: dict[tuple[str, str], float] = {}


def built(obj: ObjectModel, hand: Hand) -> int:
    """A plan built tables for (object, hand): write its disk cache file now, or at exit if
    it was written less than WRITE_INTERVAL_S ago (a re-planning controller). Returns the
    bytes written now."""
    if not disk_cache.enabled():
        return 0
    _dirty[(object_key(obj), hand_key(hand))] = (obj, hand)
    n, now = 0, time.monotonic()
    for k, (o, h) in list(_dirty.items()):  # this one, and others left waiting
        if now - _written.get(k, -math.inf) >= WRITE_INTERVAL_S:
            n += save(o, h)
    return n


@atexit.register
def flush() -> None:
    """Write every disk cache file with tables built since it was last written."""
    for obj, hand in list(_dirty.values()):
        try:
            save(obj, hand)
        except Exception:  # the cache is optional: never an error, not even at exit
            pass
    _dirty.clear()


def save(obj: ObjectModel, hand: Hand) -> int:
    """Write the disk cache file of (object, hand): its grasp space and every goal and
    heuristic table this process holds for it. Returns the bytes written (0: none)."""
    if not disk_cache.enabled():
        return 0
    k = (object_key(obj), hand_key(hand))
    space = SPACES.get(k)
    if space is None:
        return 0
    refs = _refs()
    heur: dict[Hashable, bytes] = {
        hk: blob for hk, blob in DISK_HEURISTICS.data.items() if hk[1][:2] == k  # type: ignore[index]
    }
    mine = [(hk, h) for hk, h in [*EVICTED.data.items(), *HEURISTICS.data.items()]
            if hk[1][:2] == k]  # type: ignore[index]
    for hk, _ in mine:
        EVICTED.data.pop(hk, None)
    for hk, h in mine:
        if getattr(getattr(h, "p", None), "space", space) is not space:
            continue
        try:
            heur[hk] = disk_cache.dumps(h, refs)
        except Exception:  # e.g. a closure: that heuristic is not cached on disk
            continue
    tables = {tk: {"overlap_data": t["overlap_data"], "goal_boxes": t["goal_boxes"]}
              for tk, t in TASK_TABLES.data.items() if tk[:2] == k and tk[3:] == (space.token,)}
    n = disk_cache.write(disk_cache.file_key(*k),
                         {"space": space, "tables": tables, "heuristics": heur},
                         {ObjectModel: "obj", Hand: "hand"})
    fk = getattr(obj, "_vftwin_file_key", None)
    if fk is not None:  # the parsed object file, once
        n += disk_cache.write(fk, obj, {})
        obj._vftwin_file_key = None  # type: ignore[attr-defined]
    space.misses = 0
    _dirty.pop(k, None)
    _written[k] = time.monotonic()
    return n


def catalog_task(
    task_id: str, catalog_dirs: Sequence[Path | str] | None = None
) -> tuple[ObjectModel, Task, str | None]:
    """(object, task, reused) of a catalog task; the parsed object is kept per file content
    (in memory and in the disk cache), so an edited object.json is parsed again and an
    unchanged one is not. `reused`: "object", "object:disk" or None."""
    cat = Catalog(catalog_dirs)
    if "/" not in task_id:
        obj, task = cat.task(task_id)  # the catalog's own error
        return obj, task, None
    oname, tname = task_id.split("/", 1)
    check_name(oname, "object name")  # names, never paths (before any file is touched)
    check_name(tname, "task name")
    f = cat.locate(oname)
    if f is None:
        obj, task = cat.task(task_id)  # the catalog's own error for what is missing
        return obj, task, None
    data = f.read_bytes()
    if len(data) > max_file_bytes():
        obj, task = cat.task(task_id)  # the catalog's own error names the size limit
        return obj, task, None
    key = (hashlib.sha1(data).hexdigest(), str(f.parent))
    obj, label = OBJECTS.get(key), "object"
    if obj is None:
        fk = disk_cache.object_key(*key)
        obj, label = disk_cache.read(fk, {}), "object:disk"
        if not isinstance(obj, ObjectModel) or obj.name != oname:
            obj, label = load_object_file(f), None
            obj._vftwin_file_key = fk  # type: ignore[attr-defined]  (saved with the tables)
        OBJECTS.put(key, obj)
    return obj, obj.task(tname), label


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
    """Forget everything in memory, as a new process would (tests, benchmarks of cold
    planning), after writing what the disk cache lacks (flush); the disk cache stays
    (vftwin.planner.disk_cache.switch_off, or another VFTWIN_CACHE_DIR, for that)."""
    flush()
    _written.clear()
    for c in (OBJECTS, HANDS, SPACES, TASK_TABLES, HEURISTICS, DISK_HEURISTICS, EVICTED):
        c.clear()
    FROM_DISK.clear()
