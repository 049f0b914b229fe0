"""What planning reuses between plans: everything that depends only on the object, the hand
and the model is built once and shared, keyed by content (not by name). A `PlanningContext`
owns it all (its memory caches and the disk cache files it reads and writes); a process has
one by default (`DEFAULT`, which this module's functions use), and a caller that wants its own
(a test, a server holding several robots' caches apart) makes one and passes it to
`vftwin.planner.api` (`context=`). Nothing is kept on the model's objects.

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
(vftwin/planner/disk_cache.py): the space's record read the first time a process meets the
object, its tables' entries one grasp at a time as the search first asks for them
(vftwin/model/tables.py), written back after a plan that built something new. What came
from disk is named with a ":disk" suffix in `stats["reused"]` ("grasp_space:disk",
"goal_tables:disk", "heuristic:unfold:disk").
"""

from __future__ import annotations

import atexit
import dataclasses
import hashlib
import json
import math
import os
import sqlite3
import time
import uuid
import weakref
from collections import OrderedDict
from collections.abc import Callable, Hashable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy

from vftwin.model.catalog import Catalog, check_name
from vftwin.model.grasp import GraspSpace, rnd
from vftwin.model.hand import HANDS_DIR, Hand, load_hand
from vftwin.model.objects import ObjectModel, Region, Task, load_object_file
from vftwin.model.tables import SIDE_D_Z, Cells, Table
from vftwin.planner import cache_codec, disk_cache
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


class PlanningContext:
    """The caches planning reuses (in memory, bounded) and the disk cache files behind them."""

    WRITE_INTERVAL_S = 1.0  # at most one write of a file per second; the rest at flush/exit

    def __init__(self) -> None:
        self.objects = LRU(64)  # (file digest, folder) -> parsed object
        self.hands = LRU(8)  # file digest -> parsed hand
        self.spaces = LRU(16)  # (object key, hand key) -> GraspSpace
        self.task_tables_lru = LRU(32)  # (object key, hand key, goals key, token) -> tables
        self.evicted = LRU(32)  # heuristics left memory, kept until their file is written
        self.heuristics = LRU(16, self._keep_for_disk)
        self.files = LRU(64)  # grasp space token -> the disk cache file its tables come from
        self.opened = LRU(16)  # cache file key -> the file (None: there is none)
        self._signatures: dict[str, tuple] = {}  # token -> its record's sizes when stored
        # token -> how many of its grasps its file numbers alike (entries naming no other
        # grasp are served: disk_cache.CacheFile.chunk); 0 for a space the file never had
        self._trusted: dict[str, int] = {}
        self._object_files: dict[str, str] = {}  # object content key -> its file's cache key
        self._hand_files: dict[str, str] = {}  # hand content key -> its file's digest
        self._parsed: weakref.WeakKeyDictionary[ObjectModel, str] = weakref.WeakKeyDictionary()
        # catalog file key -> the object read from that file's content: the object record a
        # file holds (a grasp space built with an earlier content of the same geometry is
        # shared with it, but its object has that content's tasks, not this one's)
        self._file_objects: weakref.WeakValueDictionary[str, ObjectModel] = (
            weakref.WeakValueDictionary())
        self._object_keys: weakref.WeakKeyDictionary[ObjectModel, str] = (
            weakref.WeakKeyDictionary())
        self._hand_keys: dict[int, tuple[weakref.ref, str]] = {}
        self._dirty: dict[tuple[str, str], tuple[ObjectModel, Hand]] = {}
        self._written: dict[tuple[str, str], float] = {}
        _CONTEXTS.add(self)

    # -- content keys ------------------------------------------------------------------------
    def object_key(self, obj: ObjectModel) -> str:
        """The content key of an object's geometry (its faces), computed once per object."""
        k = self._object_keys.get(obj)
        if k is None:
            faces = {fid: (f.normal.round(12).tolist(), f.vertices.round(12).tolist())
                     for fid, f in obj.faces.items()}
            k = self._object_keys[obj] = _digest(faces)
        return k

    def hand_key(self, hand: Hand) -> str:
        """The content key of a hand: its file and every value it holds, so a hand changed in
        code (`dataclasses.replace`, e.g. the atlas's hand with its limits lifted) never
        shares a grasp space, whose finger angles obey its hand's joint limits, with its
        file's hand. Computed once per hand (frozen: its values never change)."""
        got = self._hand_keys.get(id(hand))
        if got is not None and got[0]() is hand:
            return got[1]
        values = {f.name: getattr(hand, f.name) for f in dataclasses.fields(hand)
                  if f.name != "spec"}
        k = _digest([hand.spec, values])
        self._hand_keys[id(hand)] = (weakref.ref(hand), k)
        return k

    # -- what plans reuse --------------------------------------------------------------------
    def grasp_space(self, obj: ObjectModel, hand: Hand) -> tuple[GraspSpace, str | None]:
        """The grasp space of (object, hand) and where it came from: "grasp_space" (memory),
        "grasp_space:disk" or None (built now)."""
        k = (self.object_key(obj), self.hand_key(hand))
        space = self.spaces.get(k)
        if space is not None:
            return space, "grasp_space"
        space, label = self._from_disk(obj, hand), "grasp_space:disk"
        if space is None:
            space, label = GraspSpace(obj, hand), None
        self.spaces.put(k, space)
        return space, label

    def task_tables(self, key: tuple) -> tuple[dict, str | None]:
        """A task's goal tables (`overlap_data`, `goal_boxes`: Tables keyed by grasp) and
        where they came from; the Problem adds its `overlap` function over them."""
        t = self.task_tables_lru.get(key)
        if t is not None:
            return t, "goal_tables"
        cf = self.files.get(key[3])
        names = _task_names(key[1], key[2])
        n = self._trusted.get(key[3], 0)
        t = {"overlap_data": Table(source=cf, name=names["overlap_data"], cells=SIDE_D_Z,
                                   trusted=n),
             "goal_boxes": Table(source=cf, name=names["goal_boxes"], trusted=n)}
        self.task_tables_lru.put(key, t)
        if cf is not None and cf.has_table(names["overlap_data"]):
            return t, "goal_tables:disk"
        return t, None

    def heuristic(self, name: str, problem: Problem, make: Callable[[], T]
                  ) -> tuple[T, str | None]:
        """A reusable heuristic's prepared function for this problem's reuse_key, and where
        it came from: "heuristic:NAME", "heuristic:NAME:disk" or None (made now)."""
        k = (name, problem.reuse_key)
        h = self.heuristics.get(k)
        if h is not None:
            return h, f"heuristic:{name}"
        cf = self.files.get(problem.space.token)
        if cf is not None:
            h = _load_object(cf, _heuristic_name(name, problem), _heuristic_refs(problem),
                             self._trusted.get(problem.space.token, 0))
            if h is not None:
                self.heuristics.put(k, h)
                return h, f"heuristic:{name}:disk"
        h = make()
        self.heuristics.put(k, h)
        return h, None

    def catalog_task(self, task_id: str, catalog_dirs: Sequence[Path | str] | None = None
                     ) -> tuple[ObjectModel, Task, str | None]:
        """(object, task, reused) of a catalog task; the parsed object is kept per file
        content (in memory and in the disk cache), so an edited object.json is parsed again
        and an unchanged one is not. `reused`: "object", "object:disk" or None."""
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
        obj, label = self.objects.get(key), "object"
        if obj is None:
            fk = disk_cache.object_key(*key)
            cf = self._open(fk)
            rec = cf.blob("object") if cf is not None else None
            obj, label = _object_record(rec, oname), "object:disk"
            if obj is None:
                obj, label = load_object_file(f), None
                self._parsed[obj] = fk  # written with its tables
            else:
                self._object_keys[obj] = rec[2]  # type: ignore[index]
            self._object_files[self.object_key(obj)] = fk
            self._file_objects[fk] = obj
            self.objects.put(key, obj)
        return obj, obj.task(tname), label

    def hand(self, name_or_path: str = "reference", obj: ObjectModel | None = None
             ) -> tuple[Hand, str | None]:
        """A hand file, parsed once per content (vftwin.model.hand.load_hand for the rules),
        and where it came from: "hand" (memory), "hand:disk" (the cache file of `obj`, which
        holds the hands planned with it) or None (parsed now)."""
        p = Path(name_or_path)
        if not p.suffix:
            p = HANDS_DIR / f"{name_or_path}.json"
        if not p.is_file():
            return load_hand(name_or_path), None  # its error
        digest = hashlib.sha1(p.read_bytes()).hexdigest()
        h = self.hands.get(digest)
        if h is not None:
            return h, "hand"
        fk = self._object_files.get(self.object_key(obj)) if obj is not None else None
        cf = self._open(fk) if fk is not None else None
        rec = cf.blob(f"hand:{digest}") if cf is not None else None
        h, label = _hand_record(rec), "hand:disk"
        if h is None:
            h, label = load_hand(name_or_path), None
            self._hand_files[self.hand_key(h)] = digest  # written with its object's tables
            if cf is not None and obj is not None and disk_cache.enabled():
                # the tables are there (made with another file of this hand's content, so
                # under another digest), and a plan that builds none would never add this
                # file's blob: written at the next save or at exit, so the next process reads it
                self._dirty.setdefault((self.object_key(obj), self.hand_key(h)), (obj, h))
        else:
            self._hand_keys[id(h)] = (weakref.ref(h), rec[2])  # type: ignore[index]
        self.hands.put(digest, h)
        return h, label

    # -- the disk cache ----------------------------------------------------------------------
    def _keep_for_disk(self, hk: Hashable, h: Any) -> None:
        """A heuristic leaving memory: kept (bounded) until its object's disk cache file is
        next written, so the file holds it (written then, outside any plan's time)."""
        if disk_cache.enabled():
            self.evicted.put(hk, h)

    def _open(self, key: str) -> disk_cache.CacheFile | None:
        """The cache file of `key`, opened once."""
        if key in self.opened.data:
            cf = self.opened.get(key)
            if cf is None or not cf.bad:
                return cf
        cf = disk_cache.CacheFile.open(key)
        self.opened.put(key, cf)
        return cf

    def _file_key(self, obj: ObjectModel, hand: Hand) -> str:
        """The cache file of (object, hand): its catalog file's (one file per object file,
        with the object, its hands and every hand's grasp space), else its geometry's and
        the hand's (an object made in code)."""
        ok = self.object_key(obj)
        return self._object_files.get(ok) or disk_cache.file_key(ok, self.hand_key(hand))

    def _hk(self, hand: Hand) -> str:
        """The short name of a hand in its object's cache file (records and tables)."""
        return self.hand_key(hand)[:16]

    def _from_disk(self, obj: ObjectModel, hand: Hand) -> GraspSpace | None:
        cf = self._open(self._file_key(obj, hand))
        if cf is None:
            return None
        name = f"space:{self._hk(hand)}"
        rec = cf.blob(name, {"obj": obj, "hand": hand})
        try:
            _, state, tables = rec  # type: ignore[misc]
            template = GraspSpace(obj, hand).__getstate__()
            trusted = len(state["grasps"])  # the record's numbering is the file's
            _bind_tables(state, tables, cf, name, trusted)
            # a record of another shape (another version of these keys) is not used
            if not all(type(state.get(a)) is type(v) for a, v in template.items()):
                return None
            if state["obj"] is not obj or state["hand"] is not hand:
                return None
            space = object.__new__(GraspSpace)
            space.__setstate__(state)
        except Exception:  # not a record of ours: the space is built, the file written again
            return None
        # a new name for this instance's grasp numbering: the instance evicted from the LRU
        # may still be held by tables in memory (a task's overlap function, a heuristic)
        # under the old token; those must never serve this instance
        space.token = uuid.uuid4().hex
        self.files.put(space.token, cf)
        self._signatures[space.token] = _signature(state)
        self._trusted[space.token] = trusted
        return space

    def built(self, obj: ObjectModel, hand: Hand) -> int:
        """A plan built tables for (object, hand): write its disk cache file now, or at flush
        (exit) if it was written less than WRITE_INTERVAL_S ago (a re-planning controller).
        Returns the bytes written now."""
        if not disk_cache.enabled():
            return 0
        self._dirty[(self.object_key(obj), self.hand_key(hand))] = (obj, hand)
        n, now = 0, time.monotonic()
        for k, (o, h) in list(self._dirty.items()):  # this one, and others left waiting
            if now - self._written.get(k, -math.inf) >= self.WRITE_INTERVAL_S:
                n += self.save(o, h)
        return n

    def flush(self) -> None:
        """Write every disk cache file with tables built since it was last written."""
        for obj, hand in list(self._dirty.values()):
            try:
                self.save(obj, hand)
            except Exception:  # the cache is optional: never an error, not even at exit
                pass
        self._dirty.clear()

    def save(self, obj: ObjectModel, hand: Hand) -> int:
        """Write what was built for (object, hand) to its disk cache file: the grasp space's
        record and the entries of its tables (per grasp and cell) that the file lacks, and
        every goal and heuristic table of it. Returns the bytes the file grew by."""
        if not disk_cache.enabled():
            return 0
        k = (self.object_key(obj), self.hand_key(hand))
        space = self.spaces.get(k)
        if space is None:
            return 0
        n = 0
        try:
            n = self._save_space(space, k)
        except (OSError, sqlite3.Error):  # full, read-only, locked: no cache
            pass
        space.misses = 0
        self._dirty.pop(k, None)
        self._written[k] = time.monotonic()
        disk_cache.prune()
        return n

    def _save_space(self, space: GraspSpace, k: tuple[str, str]) -> int:
        obj, hand = space.obj, space.hand
        fk = self._file_key(obj, hand)
        cf = self.files.get(space.token)
        if cf is None or cf.bad or cf.key != fk:
            cf = self._open(fk)
        if cf is None and os.path.lexists(disk_cache.path_of(fk)):
            return 0  # there but not opened (busy, or not this user's): never replaced
        fresh = cf is None or cf.bad
        if fresh:  # none, or an entry of it did not decode: a new file
            cf = disk_cache.CacheFile.create(fk)
            self.opened.put(fk, cf)
            if cf is None:
                return 0
        self.files.put(space.token, cf)
        before = cf.size()
        state = space.__getstate__()
        tables = {a: v for a, v in state.items() if type(v) is Table}
        record = {a: v for a, v in state.items() if type(v) is not Table}
        ours = _grasp_ids(space)
        hk = self._hk(hand)
        sname = f"space:{hk}"
        live = [(f"{sname}:{a}", v) for a, v in space.__dict__.items() if type(v) is Table]
        live += [(f"{sname}:{a}", space.__dict__[a]) for a in ("_disk_contact", "_disk_pivoted")]
        owner = self._file_objects.get(fk, obj)  # the object of the file's own content
        with cf.writing() as w:
            if fresh or self._parsed.get(owner) == fk:  # the object, once
                self._parsed.pop(owner, None)
                w.blob("object", ("object", owner, self.object_key(owner)))
            digest = self._hand_files.pop(self.hand_key(hand), None)
            if digest is not None:
                w.blob(f"hand:{digest}", ("hand", hand, self.hand_key(hand)))
            stored = None if fresh else cf.blob(f"grasp_ids:{hk}")
            if isinstance(stored, list) and stored != ours[:len(stored)]:
                # another process numbered grasps otherwise (after those both had from the
                # file): nothing of this one's is added, since even an entry of a grasp both
                # number alike may name one they do not (a rotation's or a pivot's landing)
                return 0
            sig = _signature(state)
            if fresh or stored is None or sig != self._signatures.get(space.token):
                w.blob(sname, ("space", record, _tables_of(state)), {id(obj): "obj",
                                                                   id(hand): "hand"})
                w.blob(f"grasp_ids:{hk}", ours)
            for a, t in tables.items():
                _write_table(w, cf, f"{sname}:{a}", t, fresh, len(ours))
            for tk, t in self.task_tables_lru.data.items():
                if tk[:2] == k and tk[3] == space.token:
                    for field, name in _task_names(tk[1], tk[2]).items():
                        _write_table(w, cf, name, t[field], fresh, len(ours))
                        live.append((name, t[field]))
            for hkey, h in self._heuristics_of(space, k):
                live += _write_heuristic(w, cf, hkey, h, fresh, len(ours))
        self._signatures[space.token] = sig
        self._trusted[space.token] = len(ours)  # the file's numbering is now this one's
        for name, t in live:  # later lookups read from this file, later saves add to it
            t.bind(cf, name, len(ours))
        return max(0, cf.size() - before)

    def _heuristics_of(self, space: GraspSpace, k: tuple[str, str]
                       ) -> list[tuple[Hashable, Any]]:
        mine = [(hk, h) for hk, h in [*self.evicted.data.items(), *self.heuristics.data.items()]
                if hk[1][:2] == k]  # type: ignore[index]
        for hk, _ in mine:
            self.evicted.data.pop(hk, None)
        return [(hk, h) for hk, h in mine if getattr(h, "p", None) is not None
                and h.p.space is space]

    def clear(self) -> None:
        """Forget everything in memory, as a new process would (tests, benchmarks of cold
        planning), after writing what the disk cache lacks (flush); the disk cache stays
        (vftwin.planner.disk_cache.switch_off, or another VFTWIN_CACHE_DIR, for that)."""
        self.flush()
        for c in (self.objects, self.hands, self.spaces, self.task_tables_lru, self.heuristics,
                  self.evicted, self.files, self.opened):
            c.clear()
        for m in (self._signatures, self._trusted, self._object_files, self._hand_files,
                  self._written, self._hand_keys):
            m.clear()
        self._parsed.clear()
        self._file_objects.clear()
        self._object_keys.clear()


_CONTEXTS: weakref.WeakSet[PlanningContext] = weakref.WeakSet()


@atexit.register
def _flush_all() -> None:
    for ctx in list(_CONTEXTS):
        ctx.flush()


def _digest(x: Any) -> str:
    return hashlib.sha1(json.dumps(x, sort_keys=True, default=str).encode()).hexdigest()


def goals_key(goals: list[Region]) -> str:
    return _digest([(g.name, g.face, list(g.polygon.exterior.coords)) for g in goals])


def _object_record(rec: Any, name: str) -> ObjectModel | None:
    """The object of a cache record ("object", obj, content key), if it is a whole one."""
    if not (type(rec) is tuple and len(rec) == 3 and rec[0] == "object"
            and isinstance(rec[1], ObjectModel) and type(rec[2]) is str):
        return None
    obj = rec[1]
    parts = {"faces": dict, "regions": dict, "tasks": dict, "vertices": numpy.ndarray,
             "spec": dict}
    if obj.name != name or not all(isinstance(obj.__dict__.get(a), t) for a, t in parts.items()):
        return None
    return obj


def _hand_record(rec: Any) -> Hand | None:
    """The hand of a cache record ("hand", hand, content key), if it is a whole one."""
    if not (type(rec) is tuple and len(rec) == 3 and rec[0] == "hand"
            and isinstance(rec[1], Hand) and type(rec[2]) is str):
        return None
    h = rec[1]
    return h if all(f.name in h.__dict__ for f in dataclasses.fields(Hand)) else None


def _task_names(hand: str, goals: str) -> dict[str, str]:
    t = f"task:{hand[:16]}:{goals}"
    return {"overlap_data": f"{t}:overlap_data", "goal_boxes": f"{t}:goal_boxes"}


def _heuristic_name(name: str, problem: Problem) -> str:
    """The disk cache's name for a heuristic's tables: its reuse key but the space's token
    (the file is the space's own)."""
    rk = problem.reuse_key
    return f"heur:{name}:{_digest([*rk[:3], *rk[4:]])}"


def _heuristic_refs(problem: Problem) -> dict[str, Any]:
    """What a stored heuristic may refer to: the problem's own objects, by name."""
    refs: dict[str, Any] = {"problem": problem, "obj": problem.obj, "hand": problem.hand,
                            "space": problem.space}
    refs.update({f"c:{c.name}": c for c in problem.constraints})
    refs.update({f"p:{p.name}": p for p in problem.primitives})
    return refs


def _load_object(cf: disk_cache.CacheFile, name: str, refs: dict[str, Any], trusted: int
                 ) -> Any | None:
    """The object stored as record `name` (its tables bound to the file), or None; None too
    when it was written with a grasp numbering of more than `trusted` grasps (it may name
    grasps this process numbers otherwise)."""
    rec = cf.blob(name, refs)
    try:
        cls, state, tables, n = rec  # type: ignore[misc]
        if not isinstance(state, dict) or type(n) is not int or n > trusted:
            return None
        _bind_tables(state, tables, cf, name, trusted)
        return cache_codec.rebuild(cls, state)
    except Exception:  # not a record of ours (a corrupt entry is computed again)
        return None


def _bind_tables(state: dict, tables: Any, cf: disk_cache.CacheFile, name: str, trusted: int
                 ) -> None:
    """The record's tables, read from `cf` on demand: {attribute: its cells' layout}."""
    for a, cells in tables.items():
        if type(a) is not str:
            raise TypeError("a table's name is not a string")
        state[a] = Table(source=cf, name=f"{name}:{a}", trusted=trusted,
                         cells=tuple((int(i), float(size)) for i, size in cells))


def _tables_of(state: dict) -> dict[str, Cells]:
    return {a: v.cells for a, v in state.items() if type(v) is Table}


def _signature(state: dict) -> tuple:
    """The sizes of a space record's parts: when they grow, the record is stored again."""
    return tuple((k, len(v)) for k, v in sorted(state.items())
                 if type(v) is not Table and hasattr(v, "__len__"))


def _grasp_ids(space: GraspSpace) -> list:
    """What identifies each grasp of a space, in its numbering."""
    return [[g.left_face, g.right_face, [rnd(x) for x in g.distal]] for g in space.grasps]


def _write_heuristic(w: disk_cache.Writer, cf: disk_cache.CacheFile, hk: Hashable, h: Any,
                     fresh: bool, limit: int) -> list[tuple[str, Table]]:
    """Store a heuristic's record and tables; returns its live tables by their names."""
    name = _heuristic_name(hk[0], h.p)  # type: ignore[index]
    try:
        cls = cache_codec.name_of(h)
        state = cache_codec.state_of(h)
    except cache_codec.EncodeError:  # e.g. a closure: that heuristic is not cached on disk
        return []
    tables = {a: v for a, v in state.items() if type(v) is Table}
    record = {a: v for a, v in state.items() if type(v) is not Table}
    refs = {id(v): r for r, v in _heuristic_refs(h.p).items()}
    if not w.blob(name, (cls, record, _tables_of(state), limit), refs):
        return []
    for a, t in tables.items():
        _write_table(w, cf, f"{name}:{a}", t, fresh, limit)
    return [(f"{name}:{a}", h.__dict__[a]) for a in tables if type(h.__dict__.get(a)) is Table]


def _write_table(w: disk_cache.Writer, cf: disk_cache.CacheFile, name: str, t: Table,
                 fresh: bool, limit: int) -> None:
    """The entries of `t` the file lacks, per grasp and cell (below grasp `limit`); all of
    them for a new file or a table that was never read from this one."""
    every = fresh or t.source is not cf
    done, failed = set(), set()
    for (gid, cell), entries in t.by_cell().items():
        if gid is None or gid >= limit or not (every or gid in t.dirty):
            continue
        (done if w.chunk(name, gid, cell, entries, limit) else failed).add(gid)
    t.dirty.difference_update(done - failed)
    t.dirty.discard(None)


disk_cache.model_version()  # the model's source read once, at start-up (never timed)
DEFAULT = PlanningContext()  # the process's own (this module's functions)
# the default context's caches and operations, by their former module-level names
OBJECTS, HANDS, SPACES = DEFAULT.objects, DEFAULT.hands, DEFAULT.spaces
TASK_TABLES, HEURISTICS, EVICTED = DEFAULT.task_tables_lru, DEFAULT.heuristics, DEFAULT.evicted


def context(ctx: PlanningContext | None = None) -> PlanningContext:
    """`ctx`, or the process's default context."""
    return DEFAULT if ctx is None else ctx


def object_key(obj: ObjectModel) -> str:
    return DEFAULT.object_key(obj)


def hand_key(hand: Hand) -> str:
    return DEFAULT.hand_key(hand)


def grasp_space(obj: ObjectModel, hand: Hand) -> tuple[GraspSpace, str | None]:
    return DEFAULT.grasp_space(obj, hand)


def catalog_task(task_id: str, catalog_dirs: Sequence[Path | str] | None = None
                 ) -> tuple[ObjectModel, Task, str | None]:
    return DEFAULT.catalog_task(task_id, catalog_dirs)


def hand(name_or_path: str = "reference", obj: ObjectModel | None = None
         ) -> tuple[Hand, str | None]:
    return DEFAULT.hand(name_or_path, obj)


def save(obj: ObjectModel, hand: Hand) -> int:
    return DEFAULT.save(obj, hand)


def flush() -> None:
    DEFAULT.flush()


def clear() -> None:
    DEFAULT.clear()
