"""The planner's disk cache (vftwin/planner/disk_cache.py): a hit plans exactly what a cold
plan does, a changed object or hand is not served, corrupt files are rebuilt, writers racing
leave a whole file, the folder stays bounded, and it can be switched off."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.planner import cache_codec, disk_cache, reuse
from vftwin.planner.api import plan

ROOT = Path(__file__).resolve().parents[2]
TASKS = Catalog().task_ids()
DISK = {"grasp_space:disk", "goal_tables:disk", "heuristic:unfold:disk"}


def _plan_of(doc: dict) -> dict:
    """What a plan says (everything but its statistics)."""
    return {k: v for k, v in doc.items() if k != "stats"}


def _files() -> list[Path]:
    return sorted(disk_cache.folder().glob(f"*{disk_cache.SUFFIX}"))


def _fresh(task: str, **kw) -> dict:
    reuse.clear()  # a new process: nothing in memory
    return plan(task, **kw).to_json()


def test_a_disk_hit_plans_exactly_what_a_cold_plan_does_for_every_paper_task():
    cold = {t: _fresh(t) for t in TASKS}  # writes the cache as it goes
    assert _files(), "nothing was written to the disk cache"
    assert all(not (DISK & set(d["stats"]["reused"])) for t, d in cold.items()
               if t.endswith("/1")), "the first task of an object found a cache already"
    for t in TASKS:
        hit = _fresh(t)
        assert DISK | {"object:disk"} <= set(hit["stats"]["reused"]), (t, hit["stats"]["reused"])
        assert _plan_of(hit) == _plan_of(cold[t]), t
        assert hit["stats"]["expanded"] == cold[t]["stats"]["expanded"], t


def _catalog_copy(tmp_path: Path, name: str = "square_prism") -> Path:
    cat = tmp_path / "catalog"
    src = Catalog().locate(name)
    assert src is not None
    shutil.copytree(src.parent, cat / name)
    return cat


def test_a_changed_region_or_hand_is_not_served_from_the_cache(tmp_path):
    cat = _catalog_copy(tmp_path)
    task = "square_prism/1"
    _fresh(task, catalog_dirs=[cat])
    assert DISK <= set(_fresh(task, catalog_dirs=[cat])["stats"]["reused"])
    # one goal region of the task shrunk by 1 mm: its goal and heuristic tables are stale
    f = cat / "square_prism" / "object.json"
    spec = json.loads(f.read_text())
    goal = spec["tasks"]["1"]["goals"][0]
    poly = spec["regions"][goal]["polygon"]
    spec["regions"][goal]["polygon"] = [[x * 0.95, y * 0.95] for x, y in poly]
    f.write_text(json.dumps(spec))
    changed = _fresh(task, catalog_dirs=[cat])
    assert "object:disk" not in changed["stats"]["reused"]  # another file: parsed again
    assert "goal_tables:disk" not in changed["stats"]["reused"]
    assert "heuristic:unfold:disk" not in changed["stats"]["reused"]
    disk_cache.switch_off()
    try:
        assert _plan_of(changed) == _plan_of(_fresh(task, catalog_dirs=[cat]))
    finally:
        disk_cache.switch_off(False)
    # another hand (fingers 1 mm longer): nothing of the reference hand's is served
    hand = json.loads((reuse.HANDS_DIR / "reference.json").read_text())
    hand["finger_length"] += 0.001
    hf = tmp_path / "longer.json"
    hf.write_text(json.dumps(hand))
    other = _fresh(task, catalog_dirs=[cat], hand=str(hf))
    assert not (DISK & set(other["stats"]["reused"]))


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty"])
def test_a_corrupt_cache_file_is_ignored_and_rebuilt(damage):
    task = "hexagonal_prism_short/2"
    cold = _fresh(task)
    files = _files()
    assert len(files) == 1  # the object file's: the parsed object, its hand and their tables
    for f in files:
        data = f.read_bytes()
        f.write_bytes({"garbage": os.urandom(2000), "truncated": data[: len(data) // 2],
                       "empty": b""}[damage])
    again = _fresh(task)  # no error, nothing from disk, the same plan
    assert not ((DISK | {"object:disk"}) & set(again["stats"]["reused"]))
    assert _plan_of(again) == _plan_of(cold)
    assert DISK <= set(_fresh(task)["stats"]["reused"])  # rebuilt: served again


def test_two_processes_writing_at_once_leave_a_whole_file():
    code = ("import os; os.environ['VFTWIN_PLUGINS'] = 'none'\n"
            "from vftwin.planner.api import plan\n"
            "for t in ['rectangular_prism_small/1', 'rectangular_prism_small/2']: plan(t)\n")
    env = {**os.environ, "VFTWIN_CACHE_DIR": str(disk_cache.folder())}
    procs = [subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, env=env)
             for _ in range(2)]
    assert [p.wait(timeout=120) for p in procs] == [0, 0]
    assert len(_files()) == 1 and not list(disk_cache.folder().glob(".*.tmp"))
    for t in ("rectangular_prism_small/1", "rectangular_prism_small/2"):
        assert DISK <= set(_fresh(t)["stats"]["reused"]), t


def test_the_folder_is_bounded(monkeypatch):
    """Past VFTWIN_CACHE_MAX_MB the least recently used files go first."""
    import time

    order = ("square_prism/1", "hexagonal_prism_tall/1", "rectangular_prism_curved/1")
    made = []
    for t in order:
        before = set(_files())
        _fresh(t)
        reuse.flush()
        made.append(set(_files()) - before)  # the object file and its tables
        time.sleep(0.02)  # distinct modification times
    oldest = min(set().union(*made), key=lambda f: f.stat().st_mtime)
    limit = int(1.5 * max(sum(f.stat().st_size for f in m) for m in made))
    monkeypatch.setenv(disk_cache.ENV_MAX_MB, str(limit / 1e6))
    _fresh("rectangular_prism_small/1")
    reuse.flush()
    left = set(_files())
    assert sum(f.stat().st_size for f in left) <= limit
    assert oldest not in left and len(left) < 8  # the oldest went first
    assert max(left, key=lambda f: f.stat().st_mtime) not in set().union(*made)  # newest stays


def test_switched_off_by_the_environment_and_by_plan_no_cache(monkeypatch, tmp_path):
    monkeypatch.setenv(disk_cache.ENV_SWITCH, "off")
    _fresh("rectangular_prism_small/1")
    reuse.flush()
    assert not _files()
    monkeypatch.delenv(disk_cache.ENV_SWITCH)
    from typer.testing import CliRunner

    from vftwin.cli.main import app

    try:
        r = CliRunner().invoke(app, ["plan", "rectangular_prism_small/1", "--no-cache", "--json",
                                    "--model", "reference"])
        assert r.exit_code == 0, r.output
        reuse.flush()
        assert not _files()
        r = CliRunner().invoke(app, ["plan", "rectangular_prism_small/1", "--json", "--model",
                                    "reference"])
        assert r.exit_code == 0, r.output
        reuse.flush()
        assert len(_files()) == 1
    finally:
        disk_cache.switch_off(False)


def test_the_key_follows_the_model_code():
    """An upgrade (another version or source of a model module) keys other files."""
    v = disk_cache.model_version()
    assert disk_cache.file_key("o", "h") != disk_cache.file_key("o2", "h")
    disk_cache.model_version.cache_clear()
    try:
        orig = disk_cache.MODEL_MODULES
        disk_cache.MODEL_MODULES = orig[:-1]
        assert disk_cache.model_version() != v
    finally:
        disk_cache.MODEL_MODULES = orig
        disk_cache.model_version.cache_clear()
    assert disk_cache.model_version() == v


def test_a_space_reloaded_after_its_eviction_never_serves_the_old_instance_tables():
    """In a long-lived process (a campaign, a test worker) the grasp space can leave memory
    while its task's goal tables stay: the space read back from the disk is another instance,
    and the grasps it meets next get ids the evicted one never had. Its tables must not be the
    evicted instance's (they raised IndexError, or gave another grasp's overlap)."""
    import numpy as np

    from vftwin.planner.api import make_problem

    reuse.clear()
    p1 = make_problem("square_prism/1")
    p1.overlaps(p1.start)
    assert reuse.save(p1.obj, p1.hand) > 0
    reuse.SPACES.clear()  # the LRU evicted the space; the task tables stay in memory
    p2 = make_problem("square_prism/1")
    assert p2.space is not p1.space and "grasp_space:disk" in p2.reused
    assert p2.space.token != p1.space.token
    n = len(p1.space.grasps)
    new = [p2.space.grasp_id(f, np.array(u, dtype=float)) for f, u in
           (("2", (0, 1, 0)), ("4", (0, -1, 0)), ("5", (0, -1, 0)), ("6", (0, 1, 0)))]
    s = GraspState(max(new), 0.06, 0.06, 0.0)
    assert s.grasp >= n  # a grasp the evicted instance never met
    ov = p2.overlaps(s)  # computed on p2's own space
    assert ov == make_problem("square_prism/1").overlaps(s)
    reuse.clear()


@pytest.mark.parametrize("table", [
    {(1, "left", 0.1, 0.0): 0.5, (1, "right", -0.0, 0.0): 1.0, (2, "left", 0.2, 0.1): True,
     (3, "right", 0.3, 0.1): 2.0},
    {(2, 0.01, (0.08, 0.08)): 70.0, (2, 0.01, (-0.02, 0.18)): 95.0, (3, 0.0, (1e300, 5e-324)): 1.0,
     (4, 0.01, (float("inf"), -0.0)): float("inf")},
    {(0, 0.1, 0.1, None, "reference"): (1.0, 2.0), (0, 0.1, 0.2, "left", "touching"): None,
     (1, 0.1, 0.1, None, "reference"): (3.0, 4.0), (5,): 7},
    {(1, "l", 0.1, 0.0): ("3", 0.001, (0.0, 0.1, 0.2, 0.3), None), (1, "r", 0.1, 0.0): ("4", 0.0,
     None, None), (2, "l", 0.1, 0.0): ("3", 0.001, (0.0, 0.1, 0.2, 0.3), None)},
    {(2**70, 1, 2, 3): 1, (True, 2, 3, 4): False, (1, 2, 3, 5): 3, (1, 2, 3, 6): 4,
     (7, 8, 9, 10): 5},
    {(1, ()): 2.0, (2, 3): 4},
])
@pytest.mark.parametrize("copies", [1, 40])
def test_tables_come_back_exactly(table, copies):
    """A table (tuple keys) is read back with its rows in their order, every key and value of
    its type (bools, ints beyond 64 bits, -0.0, inf, None, nested tuples)."""
    table = {(i, *k): v for i in range(copies) for k, v in table.items()}
    back = cache_codec.loads(cache_codec.dumps(table))
    assert list(back.items()) == list(table.items())
    for (k0, v0), (k1, v1) in zip(table.items(), back.items(), strict=True):
        assert repr(k0) == repr(k1) and repr(v0) == repr(v1)  # -0.0, True, 1 vs 1.0


def test_a_long_table_is_read_without_a_python_call_per_row(monkeypatch):
    """Rows of scalars and tuples are MessagePack's own maps and arrays: the unpacker builds
    them in C, so the extension hook is never called for a table of plain rows."""
    table = {(g, "left", 0.005 * i, 0.0): ("3", 1e-4 * i, (0.0, 0.1, 0.2, 0.3), None)
             for g in range(3) for i in range(500)}
    calls = []
    ext = cache_codec.Decoder.hook
    monkeypatch.setattr(cache_codec.Decoder, "hook",
                        lambda self, code, data: calls.append(code) or ext(self, code, data))
    assert cache_codec.loads(cache_codec.dumps(table)) == table
    assert calls == []
    states = {(GraspState(1, 0.1, 0.1, 0.0),): 1.0}  # an extension value: the hook, once
    assert cache_codec.loads(cache_codec.dumps(states)) == states and len(calls) == 1


def test_an_object_read_from_the_cache_derives_the_same_adjacency():
    """The object record leaves out the faces' adjacency (derived on first use): the object
    served from the disk cache gives the edges the object file gives."""
    _fresh("hexagonal_prism_short/1")  # plans and writes the object's cache file
    reuse.clear()
    again, _, label = reuse.catalog_task("hexagonal_prism_short/1")
    assert label == "object:disk" and "adjacency" not in again.__dict__
    fresh = Catalog().load("hexagonal_prism_short")  # parsed from its file
    assert again.adjacency.keys() == fresh.adjacency.keys()
    for f, nbrs in fresh.adjacency.items():
        assert nbrs.keys() == again.adjacency[f].keys()
        for n, (a, b) in nbrs.items():
            assert (again.adjacency[f][n][0] == a).all() and (again.adjacency[f][n][1] == b).all()


def test_a_task_added_to_an_object_file_is_served_after_the_process_that_planned_it(tmp_path):
    """One process plans a task, a task is added to the object file (same geometry, new
    content), the process plans the new task; a later process must read the object with the
    new task from that content's cache file, not the object the grasp space was built with."""
    cat = _catalog_copy(tmp_path)
    reuse.clear()
    plan("square_prism/1", catalog_dirs=[cat])  # the space is built with the first object
    reuse.flush()
    f = cat / "square_prism" / "object.json"
    spec = json.loads(f.read_text())
    spec["tasks"]["added"] = spec["tasks"]["2"]  # other goals: new tables, so written
    f.write_text(json.dumps(spec))
    added = plan("square_prism/added", catalog_dirs=[cat]).to_json()
    assert "grasp_space" in added["stats"]["reused"]  # the same geometry: the same space
    reuse.clear()  # written; a new process
    again = plan("square_prism/added", catalog_dirs=[cat]).to_json()
    assert "object:disk" in again["stats"]["reused"], again["stats"]["reused"]
    assert _plan_of(again) == _plan_of(added)


def test_a_hand_file_planned_after_a_copy_of_it_is_read_from_the_cache_next_time(tmp_path):
    """A copy of the shipped hand with other bytes (same content) plans first and writes the
    tables; the shipped file's plans then reuse them and build nothing, yet the process that
    parsed the shipped file writes its blob (at exit), so the next process reads the hand
    from the cache instead of validating its file again."""
    copy = tmp_path / "reference_copy.json"
    copy.write_text(json.dumps(json.loads((ROOT / "vftwin/data/hands/reference.json")
                                          .read_text()), indent=1))
    reuse.clear()
    plan("square_prism/1", hand=str(copy))
    reuse.flush()
    reuse.clear()  # a new process: the shipped file, whose digest the cache file lacks
    first = plan("square_prism/1").to_json()
    assert "hand:disk" not in first["stats"]["reused"]
    assert "grasp_space:disk" in first["stats"]["reused"]  # the copy's tables, reused
    reuse.flush()  # its exit
    reuse.clear()
    again = plan("square_prism/1").to_json()
    assert "hand:disk" in again["stats"]["reused"], again["stats"]["reused"]
    assert _plan_of(again) == _plan_of(first)
