"""The planner's optional disk cache: what depends only on the object, the hand and the model.

One file per key: a parsed object file (its bytes' digest), or an (object geometry, hand,
model code) with its grasp space and tables (contact regions, rotations, pivot landings,
finger angles), the goal tables of every task planned on it and each reusable heuristic's
prepared tables, all numbered by that one grasp space. vftwin/planner/reuse.py opens a file
the first time a process meets the object and writes back after a plan built something new.

* **Data, never code.** A file is an SQLite database of entries encoded by
  vftwin/planner/cache_codec.py (MessagePack, numeric arrays, WKB): reading one never imports
  a module or calls a function the file names. Each entry carries its CRC-32, each file its
  key, the format and the model's code version (`meta`): a file or entry that does not match
  is not used (the file is rebuilt, the entry computed again), never an error.
* **Read what the search touches.** Small tables (the grasps, their rotations and frames) are
  one entry; large tables keyed by grasp (`vftwin.model.tables.Table`: contacts, pivot
  landings, finger angles, goal overlaps, heuristic estimates) are one entry per (grasp,
  table, cell of its offsets and elevations): a lookup that first misses on a grasp reads that
  grasp's entries (one query, stored together), each decoded only when a lookup asks for it.
* **Where, and whose.** `$VFTWIN_CACHE_DIR`, else platformdirs' per-user cache folder
  (`user_cache_dir("vftwin")/planner`), created owner-only (0700). A folder that another user
  owns or can write (or one inside such a folder without the sticky bit) is refused: the
  cache is off for the process, said once on stderr. A file another user owns or can write,
  or that is not a regular file, is never opened.
* **Safe to share a folder between processes**: SQLite's locking; a file is created whole
  (temporary file, rename). Off with `VFTWIN_CACHE=off` or `vftwin plan --no-cache`.
* **Bounded**: `$VFTWIN_CACHE_MAX_MB` (default 256 MB; `inf`: unbounded) in all; the least
  recently used files go first. Pruning touches only files named as this cache names them
  (`<40 hex digits>.vfcache`) and owned by the user.
"""

from __future__ import annotations

import hashlib
import math
import os
import re
import sqlite3
import stat
import sys
import tempfile
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Any

import platformdirs

from vftwin.planner import cache_codec

ENV_DIR = "VFTWIN_CACHE_DIR"
ENV_SWITCH = "VFTWIN_CACHE"
ENV_MAX_MB = "VFTWIN_CACHE_MAX_MB"
DEFAULT_MAX_MB = 256.0
SUFFIX = ".vfcache"
NAME = re.compile(r"^[0-9a-f]{40}\.vfcache$")
FORMAT = "vftwin-planner-cache/6"
APPLICATION_ID = 0x76667477  # "vftw": SQLite's header field naming the application
BUSY_TIMEOUT_S = 2.0
_switched_off = False  # `vftwin plan --no-cache`
_read: set[Path] = set()  # files read since the last write (touched then: pruned last)
_refused: dict[str, str] = {}  # folder -> why it is refused (said once)
_accepted: set[str] = set()  # folders found usable

# the modules whose code the cached tables depend on (their source keys the cache): the
# model, the built-in primitives, constraints and heuristics, and the planner's own tables
MODEL_MODULES = (
    "vftwin/model/*.py",
    "vftwin/plugins_builtin/*.py",
    "vftwin/planner/problem.py",
    "vftwin/planner/reuse.py",
    "vftwin/planner/cache_codec.py",
    "vftwin/schemas/*.py",  # what a parsed object or hand file was checked against
    "vftwin/planner/disk_cache.py",
)


def switch_off(off: bool = True) -> None:
    """Turn the disk cache off (or back on) for this process."""
    global _switched_off
    _switched_off = off


def enabled() -> bool:
    return not _switched_off and os.environ.get(ENV_SWITCH, "").strip().lower() not in (
        "off", "0", "no", "false")


def folder() -> Path:
    """The configured folder (whether or not it is usable: `usable_folder`)."""
    d = os.environ.get(ENV_DIR)
    if d:
        return Path(d)
    return platformdirs.user_cache_path("vftwin", appauthor=False) / "planner"


def _unsafe(st: os.stat_result, what: str, uid: int) -> str | None:
    if st.st_uid != uid:
        return f"{what} is owned by another user (uid {st.st_uid})"
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"{what} is writable by other users (mode {stat.S_IMODE(st.st_mode):o})"
    return None


def _check_folder(d: Path) -> str | None:
    """Why `d` may not hold the cache (None: it may). Creates it owner-only when missing."""
    uid = os.geteuid()
    try:
        if not d.exists():
            d.mkdir(parents=True, mode=0o700)
            os.chmod(d, 0o700)
        st = os.lstat(d)
    except OSError as e:
        return f"cannot create or read it ({e.strerror})"
    if stat.S_ISLNK(st.st_mode) or not stat.S_ISDIR(st.st_mode):
        return "it is not a folder (or a symbolic link to one)"
    why = _unsafe(st, "it", uid)
    if why:
        return why
    # an ancestor another user can write could swap the folder for one of theirs, unless it
    # is sticky (like /tmp: only the owner may rename what is in it)
    for a in d.resolve().parents:
        try:
            sa = os.stat(a)
        except OSError:
            continue
        if sa.st_uid not in (0, uid):
            return f"its parent {a} is owned by another user (uid {sa.st_uid})"
        if sa.st_mode & (stat.S_IWGRP | stat.S_IWOTH) and not sa.st_mode & stat.S_ISVTX:
            return f"its parent {a} is writable by other users and not sticky"
    return None


def usable_folder() -> Path | None:
    """The cache folder, or None when it is refused (said once per folder, on stderr)."""
    d = folder()
    key = str(d)
    if key in _refused:
        return None
    if key in _accepted:  # checked once per process (every plan opens files in it)
        return d
    why = _check_folder(d)
    if why is None:
        _accepted.add(key)
        return d
    _refused[key] = why
    print(f"vftwin: the planner's disk cache is off: {d}: {why} (set {ENV_DIR} to a folder "
          "of your own)", file=sys.stderr)
    return None


def max_bytes() -> float:
    """The folder's bound in bytes (math.inf: unbounded); a value that is not a number >= 0
    gives the default."""
    raw = os.environ.get(ENV_MAX_MB, "").strip()
    try:
        mb = float(raw) if raw else DEFAULT_MAX_MB
    except ValueError:
        mb = DEFAULT_MAX_MB
    if math.isnan(mb) or mb < 0:
        mb = DEFAULT_MAX_MB
    return math.inf if math.isinf(mb) else mb * 1e6


@lru_cache(maxsize=1)
def model_version() -> str:
    """The source of the modules the tables depend on (what a version number would say, and
    more: an edited checkout too; read from the files, not from installed metadata)."""
    import vftwin

    root = Path(vftwin.__file__).resolve().parents[1]
    h = hashlib.sha1(b"vftwin-model-code")
    for pattern in MODEL_MODULES:
        for f in sorted(root.glob(pattern)):
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def file_key(object_key: str, hand_key: str) -> str:
    return hashlib.sha1(f"{object_key}|{hand_key}|{model_version()}".encode()).hexdigest()


def object_key(file_digest: str, folder: str) -> str:
    """The key of a parsed object file (its bytes' digest and folder, the model's code)."""
    return hashlib.sha1(f"object|{file_digest}|{folder}|{model_version()}".encode()).hexdigest()


def path_of(key: str) -> Path:
    return folder() / f"{key}{SUFFIX}"


_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS meta (k TEXT PRIMARY KEY, v TEXT NOT NULL)",
    "CREATE TABLE IF NOT EXISTS blob (name TEXT PRIMARY KEY, data BLOB NOT NULL, "
    "crc INTEGER NOT NULL)",
    # a grasp's entries of every table lie together (one query reads them: `CacheFile.chunk`);
    # `n`: how many grasps the writer's numbering had (its entries name grasp ids below it)
    "CREATE TABLE IF NOT EXISTS chunk (gid INTEGER NOT NULL, tab TEXT NOT NULL, "
    "cell TEXT NOT NULL, data BLOB NOT NULL, crc INTEGER NOT NULL, n INTEGER NOT NULL, "
    "PRIMARY KEY (gid, tab, cell)) WITHOUT ROWID",
    "CREATE INDEX IF NOT EXISTS chunk_tab ON chunk (tab)",
)


def _meta(key: str) -> dict[str, str]:
    return {"format": FORMAT, "key": key, "model": model_version()}


def _busy(e: BaseException) -> bool:
    """Whether an SQLite error says another connection holds the file (SQLITE_BUSY or
    SQLITE_LOCKED): the file is fine, only not readable now."""
    code = getattr(e, "sqlite_errorcode", None)
    return type(code) is int and code & 0xFF in (5, 6)


def _own_file(p: Path) -> bool:
    """Whether `p` is a regular file of this user that no other user can write."""
    try:
        st = os.lstat(p)
    except OSError:
        return False
    return stat.S_ISREG(st.st_mode) and _unsafe(st, "", os.geteuid()) is None


def _discard(p: Path) -> None:
    """Delete a file of this cache's naming that cannot be used (rebuilt later)."""
    if NAME.match(p.name) and _own_file(p):
        try:
            p.unlink()
        except OSError:
            pass


def _usable_path(key: str) -> Path | None:
    """Where the file of `key` lies, if the cache is on and its folder usable."""
    if not enabled():
        return None
    d = usable_folder()
    return None if d is None else d / f"{key}{SUFFIX}"


class CacheFile:
    """One cache file: its entries, read on demand. `chunk` is the source of the `Table`s
    bound to it (vftwin.model.tables)."""

    def __init__(self, path: Path, key: str, conn: sqlite3.Connection) -> None:
        self.path, self.key, self._conn, self._pid = path, key, conn, os.getpid()
        self.objs: dict[str, Any] = {}  # what chunk entries may refer to (none today)
        self.bad = False  # an entry did not decode: the file is rewritten at the next save
        # per grasp, its stored chunks not yet asked for, as read (decoded when asked for)
        self._rows: dict[int, dict[tuple[str, str], tuple[Any, Any]]] = {}

    # -- opening ----------------------------------------------------------------------------
    @classmethod
    def open(cls, key: str) -> CacheFile | None:
        """The file of `key` if it exists, is this user's own and is a cache file of this key,
        format and model code; None otherwise (a file that is not is deleted)."""
        p = _usable_path(key)
        if p is None or not _own_file(p):
            return None
        try:
            conn = _connect(p)
            meta = dict(conn.execute("SELECT k, v FROM meta").fetchall())
            app = conn.execute("PRAGMA application_id").fetchone()[0]
        except (sqlite3.Error, ValueError) as e:
            if not _busy(e):  # busy: another process writes it (never deleted then)
                _discard(p)
            return None
        if app != APPLICATION_ID or meta != _meta(key):
            conn.close()
            _discard(p)
            return None
        _read.add(p)
        return cls(p, key, conn)

    @classmethod
    def create(cls, key: str) -> CacheFile | None:
        """A new, empty file of `key` (replacing any), or None (no usable folder, no space)."""
        p = _usable_path(key)
        if p is None:
            return None
        if os.path.lexists(p) and not _own_file(p):
            return None  # another user's file (or not a file): left as it is, never opened
        try:
            fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{key}.", suffix=".tmp")
            os.close(fd)
            try:
                conn = _connect(Path(tmp))
                conn.execute(f"PRAGMA application_id = {APPLICATION_ID}")
                for s in _SCHEMA:
                    conn.execute(s)
                conn.executemany("INSERT INTO meta VALUES (?, ?)", _meta(key).items())
                conn.commit()
                conn.close()
                os.replace(tmp, p)
            except BaseException:
                Path(tmp).unlink(missing_ok=True)
                raise
            return cls(p, key, _connect(p))
        except (OSError, sqlite3.Error):
            return None

    @property
    def conn(self) -> sqlite3.Connection:
        if self._pid != os.getpid():  # a forked worker: never share the parent's connection
            self._conn = _connect(self.path)
            self._pid = os.getpid()
        return self._conn

    # -- reading ----------------------------------------------------------------------------
    def _row(self, sql: str, args: tuple) -> bytes | None:
        try:
            row = self.conn.execute(sql, args).fetchone()
        except sqlite3.Error as e:
            self.bad = self.bad or not _busy(e)  # busy: a miss this time, the file is not bad
            return None
        if row is None:
            return None
        data, crc = row
        if not isinstance(data, bytes) or zlib.crc32(data) != crc:
            self.bad = True
            return None
        return data

    def blob(self, name: str, objs: dict[str, Any] | None = None) -> Any | None:
        """The entry `name` decoded (references resolved against `objs`), or None."""
        data = self._row("SELECT data, crc FROM blob WHERE name = ?", (name,))
        if data is None:
            return None
        try:
            return cache_codec.loads(data, objs)
        except cache_codec.DecodeError:
            self.bad = True
            return None

    def chunk(self, table: str, gid: int, cell: str = "", trusted: int = 0) -> dict | None:
        """The stored entries of `table` for grasp `gid` in `cell` (a dict), or None. The
        first ask about a grasp reads all its chunks (of every table) in one query; each is
        checked and decoded only when asked for. Entries written by a process whose grasp
        numbering had more than `trusted` grasps are not used: another process may number
        its grasps past the ones this one shares with the file otherwise (grasp ids in their
        keys and values would name other grasps here)."""
        if gid >= trusted:
            return None
        rows = self._rows.get(gid)
        if rows is None:
            try:
                got = self.conn.execute("SELECT tab, cell, data, crc, n FROM chunk "
                                        "WHERE gid = ?", (gid,)).fetchall()
            except sqlite3.Error as e:
                self.bad = self.bad or not _busy(e)  # busy: a miss this time
                return None
            rows = self._rows[gid] = {(t, c): (d, crc, n) for t, c, d, crc, n in got}
        row = rows.pop((table, cell), None)
        if row is None:
            return None
        data, crc, n = row
        if type(n) is not int or n > trusted:
            return None
        if type(data) is not bytes or zlib.crc32(data) != crc:
            self.bad = True
            return None
        try:
            got = cache_codec.loads(data, self.objs)
        except cache_codec.DecodeError:
            got = None
        if not isinstance(got, dict):
            self.bad = True
            return None
        return got

    def has_table(self, table: str) -> bool:
        """Whether the file holds entries of `table`."""
        try:
            return self.conn.execute("SELECT 1 FROM chunk WHERE tab = ? LIMIT 1",
                                     (table,)).fetchone() is not None
        except sqlite3.Error as e:
            self.bad = self.bad or not _busy(e)
            return False

    # -- writing ----------------------------------------------------------------------------
    @contextmanager
    def writing(self) -> Iterator[Writer]:
        """One transaction (SQLite's write lock, waited for at most BUSY_TIMEOUT_S)."""
        c = self.conn
        c.execute("BEGIN IMMEDIATE")
        try:
            yield Writer(self, c)
        except BaseException:
            c.rollback()
            raise
        c.commit()
        self._rows.clear()  # read again from the file as it is now

    def size(self) -> int:
        try:
            return self.path.stat().st_size
        except OSError:
            return 0


class Writer:
    """Puts entries into a CacheFile inside its transaction."""

    def __init__(self, f: CacheFile, conn: sqlite3.Connection) -> None:
        self.f, self.c = f, conn

    def blob(self, name: str, value: Any, refs: dict[int, str] | None = None) -> bool:
        """Store `value` as entry `name`; False if it cannot be encoded (not stored)."""
        try:
            data = cache_codec.dumps(value, refs)
        except cache_codec.EncodeError:
            return False
        self.c.execute("INSERT OR REPLACE INTO blob VALUES (?, ?, ?)",
                       (name, data, zlib.crc32(data)))
        return True

    def chunk(self, table: str, gid: int, cell: str, entries: dict, n: int) -> bool:
        """Store the entries of `table` for grasp `gid` in `cell`, merged with those already
        stored (another process may have added some since this one read them); `n`: the
        grasps of the writer's numbering, which the file's numbering then is (the file's
        older entries were written with a prefix of it: CacheFile.chunk)."""
        row = self.c.execute("SELECT data, crc, n FROM chunk WHERE gid = ? AND tab = ? "
                             "AND cell = ?", (gid, table, cell)).fetchone()
        if (row is not None and type(row[0]) is bytes and zlib.crc32(row[0]) == row[1]
                and type(row[2]) is int and row[2] <= n):
            try:
                old = cache_codec.loads(row[0], self.f.objs)
            except cache_codec.DecodeError:
                old = None
            if isinstance(old, dict) and not set(entries) >= set(old):
                entries = {**old, **entries}
        try:
            data = cache_codec.dumps(entries)
        except cache_codec.EncodeError:
            return False
        self.c.execute("INSERT OR REPLACE INTO chunk VALUES (?, ?, ?, ?, ?, ?)",
                       (gid, table, cell, data, zlib.crc32(data), n))
        return True


def _connect(p: Path) -> sqlite3.Connection:
    conn = sqlite3.connect(p, timeout=BUSY_TIMEOUT_S, isolation_level=None,
                           check_same_thread=False)
    conn.execute("PRAGMA trusted_schema = OFF")
    return conn


def prune() -> None:
    """Delete the least recently used cache files until the folder is within max_bytes()."""
    for p in list(_read):
        try:
            os.utime(p)
        except OSError:
            pass
    _read.clear()
    d = usable_folder()
    limit = max_bytes()
    if d is None or math.isinf(limit):
        return
    files = []
    uid = os.geteuid()
    try:
        entries = list(os.scandir(d))
    except OSError:
        return
    for e in entries:
        if not NAME.match(e.name):
            continue
        try:
            st = e.stat(follow_symlinks=False)
        except OSError:
            continue
        if stat.S_ISREG(st.st_mode) and st.st_uid == uid:
            files.append((st.st_mtime, st.st_size, Path(e.path)))
    total = sum(f[1] for f in files)
    for _, size, f in sorted(files, key=lambda x: x[0]):
        if total <= limit:
            break
        try:
            f.unlink()
        except OSError:
            continue
        total -= size
