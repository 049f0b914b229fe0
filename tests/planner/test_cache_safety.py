"""The disk cache stores data, never code, in a folder of the user's own (issue 29): planted
pickles and hostile records are never run, another user's folder or file is refused, seeded
corruptions never change a plan, odd size limits are no error, pruning touches only the
cache's own files."""

from __future__ import annotations

import json
import math
import os
import pickle
import random
import shutil
import sqlite3
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import msgpack
import pytest

from vftwin.planner import cache_codec, disk_cache, reuse
from vftwin.planner.api import plan

ROOT = Path(__file__).resolve().parents[2]
TASK = "hexagonal_prism_tall/2"
DISK = {"object:disk", "grasp_space:disk", "goal_tables:disk", "heuristic:unfold:disk"}
NOBODY = 65534


def _steps(doc: dict) -> dict:
    return {k: v for k, v in doc.items() if k != "stats"}


def _fresh(task: str = TASK) -> dict:
    reuse.clear()  # as a new process: nothing in memory
    return plan(task).to_json()


def _files(d: Path | None = None) -> list[Path]:
    return sorted((d or disk_cache.folder()).glob(f"*{disk_cache.SUFFIX}"))


class _Payload:
    """Unpickling this runs `touch MARKER` (what the old cache would have done)."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _plant_pickles(folder: Path, marker: Path) -> None:
    data = pickle.dumps(_Payload(marker))
    for key in [*(f.stem for f in _files(folder)), "0" * 40]:
        (folder / f"{key}.pickle").write_bytes(data)
        (folder / f"{key}{disk_cache.SUFFIX}").write_bytes(data)


def test_a_planted_pickle_is_never_run_and_the_plan_is_the_same(tmp_path):
    cold = _fresh()
    marker = tmp_path / "ran"
    _plant_pickles(disk_cache.folder(), marker)
    again = _fresh()
    assert not marker.exists(), "a file in the cache folder ran code"
    assert _steps(again) == _steps(cold)
    assert not (DISK & set(again["stats"]["reused"]))  # nothing usable was read
    assert DISK <= set(_fresh()["stats"]["reused"])  # rebuilt, and served again


def _hostile_record(path: Path, record: bytes) -> None:
    """The cache's own file (its header, meta, CRCs) with `record` in place of every record
    and every table entry."""
    c = sqlite3.connect(path)
    c.execute("UPDATE blob SET data = ?, crc = ?", (record, zlib.crc32(record)))
    c.execute("UPDATE chunk SET data = ?, crc = ?", (record, zlib.crc32(record)))
    c.commit()
    c.close()


def _ext(code: int, x: object) -> msgpack.ExtType:
    return msgpack.ExtType(code, msgpack.packb(x, use_bin_type=True))


def _nested_lists(depth: int) -> msgpack.ExtType:
    x: object = ()
    for _ in range(depth):
        x = _ext(cache_codec.LIST, (x,))
    return x  # type: ignore[return-value]


# hostile records, each a function of the marker file a command would touch; written as
# MessagePack (the cache's format) so that they are well formed where they claim to be
HOSTILE = {
    "object posix:system": lambda m: _ext(cache_codec.OBJECT,
                                          ("posix:system", {"command": f"touch {m}"})),
    "object builtins:eval": lambda m: _ext(cache_codec.OBJECT, ("builtins:eval", {"x": 1})),
    "named tuple subprocess:Popen": lambda m: _ext(cache_codec.NAMEDTUPLE,
                                                   ("subprocess:Popen", f"touch {m}")),
    "a space whose state is not a dict": lambda m: _ext(
        cache_codec.OBJECT, ("vftwin.model.grasp:GraspSpace", msgpack.ExtType(
            cache_codec.JSON, b"[]"))),
    "a reference to __builtins__": lambda m: msgpack.ExtType(cache_codec.REF, b"__builtins__"),
    "an unknown extension": lambda m: msgpack.ExtType(99, b"touch"),
    "an object array": lambda m: msgpack.ExtType(
        cache_codec.ARRAY, bytes((3, *b"|O8", 1)) + struct.pack("<q", 1) + b"\0" * 8),
    "a terabyte array": lambda m: msgpack.ExtType(
        cache_codec.ARRAY, bytes((3, *b"<f8", 1)) + struct.pack("<q", 10**12)),
    "an array short of its shape": lambda m: msgpack.ExtType(
        cache_codec.ARRAY, bytes((3, *b"<f8", 2)) + struct.pack("<2q", 3, 3) + b"\0" * 8),
    "a grasp state of 3 bytes": lambda m: msgpack.ExtType(cache_codec.STATE, b"abc"),
    "a geometry of garbage": lambda m: msgpack.ExtType(cache_codec.GEOMETRY, b"\x01\x02"),
    "an integer that is not one": lambda m: msgpack.ExtType(cache_codec.BIGINT, b"1e999"),
    "lists nested 5000 deep": lambda m: _nested_lists(5000),
    "a list holding a map": lambda m: _ext(cache_codec.LIST, {"a": 1}),
}
RAW_HOSTILE = {
    "arrays nested 100000 deep": b"\x91" * 100000 + b"\xc0",
    "a truncated array": b"\x93\x01",
    "a string that is not UTF-8": b"\xa2\xff\xfe",
    "a map keyed by a map": b"\x81\x80\x01",
    "trailing bytes": b"\xc0\xc0",
    "JSON text (the old format)": b'{"o":["posix:system",{"d":["command","touch M"]}]}',
}


@pytest.mark.parametrize("name", [*HOSTILE, *RAW_HOSTILE])
def test_a_hostile_record_in_a_well_formed_file_is_refused(tmp_path, name):
    cold = _fresh()
    marker = tmp_path / "ran"
    record = RAW_HOSTILE.get(name) or msgpack.packb(HOSTILE[name](marker), use_bin_type=True)
    for f in _files():
        _hostile_record(f, record)
    again = _fresh()
    assert not marker.exists()
    assert _steps(again) == _steps(cold)
    assert not ({"object:disk", "grasp_space:disk"} & set(again["stats"]["reused"]))


def test_a_folder_of_another_user_is_refused_and_nothing_in_it_is_read(tmp_path):
    """Run as a process of its own: the refusal is said once on stderr, the plan is made
    without the cache, nothing in the folder is run, read, replaced or added."""
    if os.geteuid() != 0:
        pytest.skip("needs root to give the folder to another user")
    shared = tmp_path / "shared"
    shared.mkdir(mode=0o700)
    marker = tmp_path / "ran"
    env = {**os.environ, "VFTWIN_CACHE_DIR": str(shared)}
    out = tmp_path / "first.json"
    cmd = [sys.executable, "-m", "vftwin.cli.main", "plan", TASK]
    assert subprocess.run([*cmd, "-o", out], env=env, cwd=ROOT).returncode == 0
    _plant_pickles(shared, marker)
    before = {f.name: f.read_bytes() for f in shared.iterdir()}
    os.chown(shared, NOBODY, NOBODY)
    for mode, owner in ((0o700, NOBODY), (0o777, os.geteuid())):  # theirs; or all may write
        os.chown(shared, owner, owner)
        os.chmod(shared, mode)
        second = tmp_path / "second.json"
        r = subprocess.run([*cmd, "-o", second], env=env, cwd=ROOT, capture_output=True,
                           text=True)
        assert r.returncode == 0, r.stderr
        assert r.stderr.count("disk cache is off") == 1, r.stderr
        assert not marker.exists()
        assert {f.name: f.read_bytes() for f in shared.iterdir()} == before
        doc = json.loads(second.read_text())
        assert not (DISK & set(doc["stats"]["reused"]))
        assert _steps(doc) == _steps(json.loads(out.read_text()))


def test_a_file_of_another_user_is_never_opened_nor_replaced():
    if os.geteuid() != 0:
        pytest.skip("needs root to give a file to another user")
    cold = _fresh()
    files = _files()
    for f in files:
        os.chown(f, NOBODY, NOBODY)
    theirs = {f: f.read_bytes() for f in files}
    again = _fresh()
    reuse.flush()
    assert not (DISK & set(again["stats"]["reused"]))
    assert _steps(again) == _steps(cold)
    assert {f: f.read_bytes() for f in files} == theirs  # left as they were
    for f in files:  # and one of ours that others may write: not opened either
        os.chown(f, 0, 0)
        os.chmod(f, 0o666)
    assert not (DISK & set(_fresh()["stats"]["reused"]))


def _corrupt(f: Path, rng: random.Random) -> str:
    data = bytearray(f.read_bytes())
    how = rng.choice(["flip", "zero", "random", "truncate", "swap"])
    at = rng.randrange(len(data))
    n = rng.randint(1, 8)
    if how == "flip":
        for i in range(at, min(len(data), at + n)):
            data[i] ^= 1 << rng.randrange(8)
    elif how == "zero":
        data[at:at + n] = bytes(len(data[at:at + n]))
    elif how == "random":
        data[at:at + n] = os.urandom(len(data[at:at + n]))
    elif how == "truncate":
        del data[at:]
    else:  # two 64-byte blocks exchanged
        b = rng.randrange(len(data))
        blk_a, blk_b = bytes(data[at:at + 64]), bytes(data[b:b + 64])
        if len(blk_a) == len(blk_b):
            data[at:at + 64], data[b:b + 64] = blk_b, blk_a
    f.write_bytes(bytes(data))
    return f"{how} {n} at {at} of {f.name}"


@pytest.mark.parametrize("task", [TASK, "square_prism/1"])
def test_seeded_corruptions_never_change_a_plan(task, tmp_path, monkeypatch):
    """20 seeded corruptions of the warm cache per task (40 in all): every plan the same as
    the plan from a whole cache, no error."""
    cold = _fresh(task)
    reuse.flush()
    warm = tmp_path / "warm"
    shutil.copytree(disk_cache.folder(), warm)
    rng = random.Random(f"corrupt:{task}")
    for i in range(20):
        d = tmp_path / f"c{i}"
        shutil.copytree(warm, d)
        os.chmod(d, 0o700)
        what = [_corrupt(rng.choice(_files(d)), rng) for _ in range(rng.randint(1, 3))]
        monkeypatch.setenv(disk_cache.ENV_DIR, str(d))
        got = _fresh(task)
        assert _steps(got) == _steps(cold), what
        reuse.flush()  # whatever it rewrites is whole again
        assert _steps(_fresh(task)) == _steps(cold), what


def test_another_objects_file_under_this_ones_key_is_not_used():
    cold_a = _fresh("square_prism/1")
    reuse.flush()
    a_files = _files()
    _fresh("hexagonal_prism_short/2")
    reuse.flush()
    b_files = [f for f in _files() if f not in a_files]
    for fa, fb in zip(a_files, b_files, strict=False):  # b's bytes under a's names
        shutil.copyfile(fb, fa)
    again = _fresh("square_prism/1")
    assert _steps(again) == _steps(cold_a)
    assert not (DISK & set(again["stats"]["reused"]))


@pytest.mark.parametrize("limit", ["inf", "Infinity", "nan", "-1", "lots", "", "0"])
def test_any_size_limit_is_no_error(monkeypatch, limit):
    monkeypatch.setenv(disk_cache.ENV_MAX_MB, limit)
    cold = _fresh()
    reuse.flush()
    assert _steps(_fresh()) == _steps(cold)
    if limit == "0":
        reuse.flush()
        assert not _files()  # bounded to nothing: every file of its own pruned


def test_pruning_touches_only_the_caches_own_files(monkeypatch):
    d = disk_cache.folder()
    _fresh()
    reuse.flush()
    foreign = [d / "notes.txt", d / "results.pickle", d / ("a" * 40 + ".pickle"),
               d / ("b" * 40 + ".vfcache.bak"), d / ("C" * 40 + disk_cache.SUFFIX)]
    for f in foreign:
        f.write_bytes(b"x" * 10000)
    if os.geteuid() == 0:  # named as ours, but another user's
        theirs = d / ("d" * 40 + disk_cache.SUFFIX)
        theirs.write_bytes(b"y" * 10000)
        os.chown(theirs, NOBODY, NOBODY)
        foreign.append(theirs)
    monkeypatch.setenv(disk_cache.ENV_MAX_MB, "0")
    _fresh("square_prism/1")
    reuse.flush()
    assert all(f.exists() for f in foreign)
    assert not [f for f in _files() if f not in foreign]


def test_the_folder_is_made_owner_only(tmp_path, monkeypatch):
    d = tmp_path / "new" / "cache"
    monkeypatch.setenv(disk_cache.ENV_DIR, str(d))
    _fresh()
    reuse.flush()
    assert d.is_dir() and (d.stat().st_mode & 0o777) == 0o700
    assert _files(d) and all((f.stat().st_mode & 0o077) == 0 for f in _files(d))


def test_processes_that_numbered_grasps_differently_never_mix_their_tables(monkeypatch):
    """Two processes start from one file and meet new grasps in different orders (their
    numberings diverge); the second to write adds nothing (even an entry of a grasp both
    number alike may name one they do not: a pivot's landing). Every later plan is the cold
    plan."""
    tasks = ["hexagonal_prism_tall/2", "hexagonal_prism_tall/1", "hexagonal_prism_tall/4"]
    disk_cache.switch_off()
    try:
        cold = {t: _steps(_fresh(t)) for t in tasks}
    finally:
        disk_cache.switch_off(False)
    _fresh(tasks[0])
    reuse.flush()
    (f,) = _files()
    start = f.read_bytes()
    _fresh(tasks[1])  # process A: from the file, meets the grasps of task 1
    reuse.flush()
    after_a = f.read_bytes()
    f.write_bytes(start)
    reuse.clear()
    monkeypatch.setattr(reuse.DEFAULT, "built", lambda obj, hand: 0)
    doc = plan(tasks[2]).to_json()  # process B: from the same start, meets those of task 4 first
    assert _steps(doc) == cold[tasks[2]]
    f.write_bytes(after_a)  # A wrote first
    space = next(iter(reuse.SPACES.data.values()))
    reuse.save(space.obj, space.hand)  # then B
    monkeypatch.undo()
    for t in tasks:
        assert _steps(_fresh(t)) == cold[t], t
        reuse.flush()
    for t in reversed(tasks):
        assert _steps(_fresh(t)) == cold[t], t


def test_a_process_never_reads_what_another_numbered_past_the_grasps_they_share():
    """B reads the file, numbers grasps of its own; A, from the same file, numbers others and
    writes first; B's next plan reads the file again (table entries are read when the search
    first needs them). Entries written with A's numbering name A's grasps by ids that are B's
    other grasps: B must not use them (it used to plan otherwise, or fail in a pivot with an
    IndexError). Every plan, B's and the later ones, is the cold plan, search included."""
    tasks = ["hexagonal_prism_tall/2", "hexagonal_prism_tall/1", "hexagonal_prism_tall/4"]
    seed, a_task, b_task = tasks

    def sig(doc: dict) -> tuple:
        return _steps(doc), doc["stats"]["expanded"]

    disk_cache.switch_off()
    try:
        cold = {t: sig(_fresh(t)) for t in tasks}
    finally:
        disk_cache.switch_off(False)
    reuse.clear()
    first = reuse.PlanningContext()
    plan(seed, context=first)
    first.flush()
    b = reuse.PlanningContext()
    b.WRITE_INTERVAL_S = math.inf  # B writes nothing until it is done
    assert sig(plan(b_task, context=b).to_json()) == cold[b_task]
    a = reuse.PlanningContext()
    plan(a_task, context=a)
    a.flush()  # A's numbering is the file's now
    assert sig(plan(a_task, context=b).to_json()) == cold[a_task]
    b.flush()
    later = reuse.PlanningContext()
    for t in tasks:
        later.clear()
        assert sig(plan(t, context=later).to_json()) == cold[t], t


def test_a_file_busy_in_another_process_is_a_miss_never_deleted(monkeypatch):
    """A file another connection holds (SQLite's exclusive lock, as a writer's commit does)
    cannot be read now: no cache this time, and the file is neither deleted nor replaced (it
    used to be, under the other process's open connection)."""
    _fresh()
    reuse.flush()
    (f,) = _files()
    inode = f.stat().st_ino
    monkeypatch.setattr(disk_cache, "BUSY_TIMEOUT_S", 0.05)
    holder = sqlite3.connect(f, isolation_level=None)
    holder.execute("BEGIN EXCLUSIVE")
    try:
        reuse.clear()
        doc = plan(TASK)
        reuse.flush()
        assert not (DISK & set(doc.stats["reused"]))
        assert f.exists() and f.stat().st_ino == inode
    finally:
        holder.rollback()
        holder.close()
    assert DISK <= set(_fresh()["stats"]["reused"])
