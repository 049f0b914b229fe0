"""The planner's optional disk cache: what depends only on the object, the hand and the model.

One file per (object geometry, hand, model code): the grasp space with its tables (contact
regions, rotations, pivot landings), the goal tables of every task planned on it, and the
prepared tables of each reusable heuristic (unfold's belts, walks, landings and bounds), all
built on that one grasp space so their grasp numbers agree. vftwin/planner/reuse.py loads a
file the first time a process meets the object and writes it back after a plan built
something new.

* Where: `$VFTWIN_CACHE_DIR`, else platformdirs' per-user cache folder
  (`user_cache_dir("vftwin")/planner`). Off with `VFTWIN_CACHE=off` or `vftwin plan --no-cache`.
* Key: the object's faces, the hand file's content and `model_version()` (vftwin's version
  and the source of every module the tables depend on), so editing the object, the hand or
  upgrading vftwin never serves a stale table; goals and lattice key the entries inside.
* Safe: written atomically (temporary file, fsync, rename), so two processes writing at once
  leave one whole file (the last); a file that cannot be read back (truncated, garbage, from
  another format) is ignored, deleted and rebuilt, never an error.
* Bounded: `$VFTWIN_CACHE_MAX_MB` (default 256 MB) in all; the least recently used files
  go first. A file is a pickle: the folder is the user's own, like any cache of theirs.
"""

from __future__ import annotations

import gc
import hashlib
import io
import os
import pickle
from functools import lru_cache
from pathlib import Path
from typing import Any

import platformdirs

from vftwin.storage import atomic_write_bytes

ENV_DIR = "VFTWIN_CACHE_DIR"
ENV_SWITCH = "VFTWIN_CACHE"
ENV_MAX_MB = "VFTWIN_CACHE_MAX_MB"
DEFAULT_MAX_MB = 256.0
MAGIC = b"vftwin-planner-cache/1\n"
SUFFIX = ".pickle"
_switched_off = False  # `vftwin plan --no-cache`
_read: set[Path] = set()  # files read since the last write

# the modules whose code the cached tables depend on (their source keys the cache): the
# model, the built-in primitives, constraints and heuristics, and the planner's own tables
MODEL_MODULES = (
    "vftwin/model/*.py",
    "vftwin/plugins_builtin/*.py",
    "vftwin/planner/problem.py",
    "vftwin/planner/reuse.py",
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
    d = os.environ.get(ENV_DIR)
    if d:
        return Path(d)
    return platformdirs.user_cache_path("vftwin", appauthor=False) / "planner"


def max_bytes() -> int:
    try:
        return int(float(os.environ.get(ENV_MAX_MB, DEFAULT_MAX_MB)) * 1e6)
    except ValueError:
        return int(DEFAULT_MAX_MB * 1e6)


@lru_cache(maxsize=1)
def model_version() -> str:
    """vftwin's version and the source of the modules the tables depend on."""
    from importlib import metadata

    import vftwin

    try:
        version = metadata.version("vftwin")
    except metadata.PackageNotFoundError:
        version = "unknown"
    root = Path(vftwin.__file__).resolve().parents[1]
    h = hashlib.sha1(version.encode())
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


class _Pickler(pickle.Pickler):
    """Pickles everything but the objects named in `refs` (by type), which the reader
    supplies: the current object, hand, problem and grasp space."""

    def __init__(self, f: io.BytesIO, refs: dict[type, str]) -> None:
        super().__init__(f, protocol=pickle.HIGHEST_PROTOCOL)
        self.refs = refs

    def persistent_id(self, obj: Any) -> str | None:
        return self.refs.get(type(obj))


class _Unpickler(pickle.Unpickler):
    def __init__(self, f: io.BytesIO, objs: dict[str, Any]) -> None:
        super().__init__(f)
        self.objs = objs

    def persistent_load(self, pid: Any) -> Any:
        return self.objs[pid]


def dumps(x: Any, refs: dict[type, str]) -> bytes:
    buf = io.BytesIO()
    _Pickler(buf, refs).dump(x)
    return buf.getvalue()


def loads(data: bytes, objs: dict[str, Any]) -> Any:
    return _Unpickler(io.BytesIO(data), objs).load()


def read(key: str, objs: dict[str, Any]) -> Any | None:
    """The cached bundle of `key`, or None (missing, unreadable, corrupt: then deleted)."""
    if not enabled():
        return None
    p = path_of(key)
    try:
        data = p.read_bytes()
    except OSError:
        return None
    head = MAGIC + key.encode() + b"\n"
    try:
        if not data.startswith(head):
            raise ValueError("not a cache file of this key")
        was = gc.isenabled()
        gc.disable()  # many small objects: no collection passes while they are made
        try:
            out = loads(data[len(head):], objs)
        finally:
            if was:
                gc.enable()
    except Exception:  # corrupt or foreign: ignored and rebuilt, never an error
        try:
            p.unlink(missing_ok=True)
        except OSError:
            pass
        return None
    _read.add(p)  # recently used: touched (so pruned last) at the next write, not now
    return out


def write(key: str, bundle: Any, refs: dict[type, str]) -> int:
    """Write a bundle atomically; returns its size in bytes (0: not written)."""
    if not enabled():
        return 0
    try:
        data = MAGIC + key.encode() + b"\n" + dumps(bundle, refs)
    except Exception:  # something a plugin made cannot be pickled: not cached
        return 0
    try:
        if len(data) > max_bytes():
            prune()
            return 0
        atomic_write_bytes(path_of(key), data)
        prune()
    except OSError:  # a read-only or full disk: the cache is optional
        return 0
    return len(data)


def prune() -> None:
    """Delete the least recently used files until the folder is within max_bytes()."""
    for p in list(_read):
        try:
            os.utime(p)
        except OSError:
            pass
    _read.clear()
    files = []
    for f in folder().glob(f"*{SUFFIX}"):
        try:
            st = f.stat()
        except OSError:
            continue
        files.append((st.st_mtime, st.st_size, f))
    total, limit = sum(f[1] for f in files), max_bytes()
    for _, size, f in sorted(files, key=lambda x: x[0]):
        if total <= limit:
            break
        f.unlink(missing_ok=True)
        total -= size
