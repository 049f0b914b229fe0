"""Tables of results keyed by grasp, whose entries may also lie in a store (the planner's disk
cache, vftwin/planner/disk_cache.py), read a grasp's cell at a time when a lookup first misses.

A `Table` is a dict: a hit costs what a dict lookup costs. `table[key]` on a key it does not
hold asks its source for the entries of the key's grasp and cell (once each), answers from
those, or returns `MISSING` (it never raises KeyError). Code that wants the store's entries
looks up with `table[key]` (or `take`); `get` and `in` see only what is in memory, which is
always correct, only slower (the entry is computed again).

The source is anything with `chunk(table_name, gid, cell, trusted) -> dict | None` (duck-typed:
the model layer knows nothing of the planner's store). A table's `cells` grid its keys' offsets
and elevations (`cell_of`), so a grasp's entries are read a cell at a time. `trusted`: how many
grasps of this process's numbering the store's numbering shares (its first `trusted` grasp ids
name the same grasps here and there); the store serves only entries that name no other.
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from typing import Any, Protocol


class _Missing:
    __slots__ = ()

    def __repr__(self) -> str:
        return "MISSING"

    def __bool__(self) -> bool:
        return False


MISSING: Any = _Missing()


class ChunkSource(Protocol):
    def chunk(self, table: str, gid: int, cell: str, trusted: int) -> dict | None: ...


def grasp_of(key: Hashable) -> int | None:
    """The grasp id a table key belongs to: the first element of a tuple key (an int, or a
    state's grasp), an int key itself, a state's grasp; None when the key has none."""
    k0 = key[0] if type(key) is tuple and key else key
    if type(k0) is int:
        return k0
    g = getattr(k0, "grasp", None)
    return g if type(g) is int else None


Cells = tuple[tuple[int, float], ...]  # (index in the key, cell size) per gridded value
D_CELL = 0.01  # m: a table's entries along a finger offset are stored in cells this long
Z_CELL = 0.005  # m: and along the pad's elevation in cells this high
# the usual layouts: (grasp, side, d, z, ...) and (grasp, d_left, d_right, z, ...)
SIDE_D_Z: Cells = ((2, D_CELL), (3, Z_CELL))
DL_Z: Cells = ((1, D_CELL), (3, Z_CELL))
DL: Cells = ((1, D_CELL),)


def cell_of(key: Hashable, cells: Cells) -> str:
    """The cell of a key in a grasp's entries: its gridded values' cell numbers ("" when the
    table is not gridded or the key is not of its layout)."""
    if not cells:
        return ""
    try:
        return ",".join(str(math.floor(key[i] / size)) for i, size in cells)  # type: ignore[index]
    except (TypeError, IndexError, ValueError, OverflowError):
        return ""


class Table(dict):
    """A dict of results by grasp; entries not in memory may come from `source`, one cell of
    a grasp at a time (the search of one task touches a few cells of the grasps it meets)."""

    __slots__ = ("source", "name", "loaded", "dirty", "cells", "trusted")

    def __init__(self, *args: Any, source: ChunkSource | None = None, name: str = "",
                 cells: Cells = (), trusted: int = 0, **kw: Any) -> None:
        super().__init__(*args, **kw)
        self.source = source
        self.name = name
        self.cells = cells
        self.trusted = trusted  # grasps numbered alike here and in the source
        self.loaded: set[tuple[int, str]] = set()  # (grasp, cell)s asked of the store
        self.dirty: set[int | None] = set()  # grasps with entries the store may lack

    def bind(self, source: ChunkSource | None, name: str, trusted: int = 0) -> Table:
        self.source, self.name, self.trusted = source, name, trusted
        return self

    def __missing__(self, key: Hashable) -> Any:
        src = self.source
        if src is None:
            return MISSING
        gid = grasp_of(key)
        if gid is None:
            return MISSING
        where = (gid, cell_of(key, self.cells))
        if where in self.loaded:
            return MISSING
        self.loaded.add(where)
        got = src.chunk(self.name, *where, self.trusted)
        if got:
            if self:  # what this process computed already stays
                for k in got.keys() & self.keys():
                    del got[k]
            dict.update(self, got)
        return dict.get(self, key, MISSING)

    def put(self, key: Hashable, value: Any) -> Any:
        """Store a newly computed entry (its grasp is then written back): returns it."""
        dict.__setitem__(self, key, value)
        self.dirty.add(grasp_of(key))
        return value

    def derive(self, entries: dict) -> Table:
        """A table of other `entries` with this one's store, name, layout and bookkeeping
        (shared, so writing the derived table back marks this one written too)."""
        t = Table(entries, source=self.source, name=self.name, cells=self.cells,
                  trusted=self.trusted)
        t.loaded, t.dirty = self.loaded, self.dirty
        return t

    def take(self, key: Hashable) -> Any:
        """The entry (from memory or the store), removed from memory; MISSING if none."""
        v = self[key]
        if v is not MISSING:
            dict.__delitem__(self, key)
        return v

    def by_cell(self) -> dict[tuple[int | None, str], dict]:
        """The entries in memory, grouped by (grasp, cell) (grasp None: keys of no grasp)."""
        out: dict[tuple[int | None, str], dict] = {}
        cells = self.cells
        for k, v in self.items():
            out.setdefault((grasp_of(k), cell_of(k, cells)), {})[k] = v
        return out

    def __reduce__(self) -> tuple:  # a plain dict when copied or pickled (no source)
        return (Table, (dict(self),))
