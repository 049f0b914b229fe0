"""`vftwin next` refuses impossible input (issue 29): one line on stderr and exit 2, never an
internal error or a hang, for measured states (files and stdin) and for the memory file; and
two drivers updating one memory file at once lose no update.

The fuzz runs through the CLI in-process (`vftwin.cli.main.main`, the `cli` fixture): seeded
mutations of real measured states and of a real memory file, each answered with exit 0 or 2
within CASE_LIMIT_S.
"""

from __future__ import annotations

import copy
import io
import json
import math
import random
import re
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from .test_controller import measured_from

TASK = "square_prism/2"
CASE_LIMIT_S = 5.0
N_STATES = 260  # mutated measured states
N_MEMORIES = 160  # mutated memory files
# the fuzz's calls: a short re-planning budget (the input checks are the point, not the plans)
FAST = ["--planning-budget", "0.2", "--max-steps", "100"]

Cli = Callable[..., tuple[int, str, str]]


# -- running `vftwin next` ------------------------------------------------------------------
def run_next(cli: Cli, monkeypatch: pytest.MonkeyPatch, args: list[Any],
             stdin: bytes | None = None) -> tuple[int, str, str, float]:
    """(exit code, stdout, stderr, seconds) of `vftwin next ARGS`, with `stdin` as its stdin."""
    if stdin is not None:
        monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(stdin), encoding="utf-8"))
    t0 = time.perf_counter()
    code, out, err = cli("next", *args)
    return code, out, err, time.perf_counter() - t0


def assert_clean(code: int, out: str, err: str, dt: float, what: str) -> None:
    """Exit 0 with one JSON object, or exit 2 with one line naming the problem; in time."""
    assert dt < CASE_LIMIT_S, f"{what}: {dt:.2f} s"
    assert code in (0, 2), f"{what}: exit {code}: {err}"
    assert "internal error" not in err and "Traceback" not in err, f"{what}: {err}"
    if code == 0:
        assert json.loads(out)["schema"] == "vftwin-next/1", what
    else:
        assert out == "" and err.startswith("error: ") and err.count("\n") == 1, \
            f"{what}: {err!r}"


def dumps(doc: Any) -> bytes:
    return (json.dumps(doc, indent=1, allow_nan=True) + "\n").encode()


@pytest.fixture
def base_states(plan_doc: dict[str, Any]) -> list[dict[str, Any]]:
    """Real measured states: the twin's (tests/control/data) and a perfect sensor's at the
    plan's start and after its first steps."""
    twin = json.loads((Path(__file__).parent / "data" / "square_prism_2_measured.json")
                      .read_text())
    snaps = [plan_doc["start"]] + [s["after"] for s in plan_doc["steps"][:3]]
    return [twin] + [measured_from(plan_doc, s) for s in snaps]


# -- mutations --------------------------------------------------------------------------------
def leaves(doc: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """The paths of every value in `doc` (containers included), depth first."""
    out = [path]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += leaves(v, path + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += leaves(v, path + (i,))
    return out


def get(doc: Any, path: tuple[Any, ...]) -> Any:
    for p in path:
        doc = doc[p]
    return doc


def put(doc: Any, path: tuple[Any, ...], value: Any) -> Any:
    """A copy of `doc` with the value at `path` replaced (deleted: `value` is DELETE)."""
    doc = copy.deepcopy(doc)
    if not path:
        return value
    parent = get(doc, path[:-1])
    if value is DELETE:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return doc


DELETE = object()
ODD_VALUES: list[Any] = [None, True, "abc", "", [], {}, [1, 2], 0, -1, 1e308, -1e308, 1e-300,
                         float("nan"), float("inf"), -float("inf"), 10**30, 9.9, -9.9, 1e5,
                         "1e400", {"a": 1}, [[0.0, 0.0]] * 3]


def generic_mutation(rng: random.Random, doc: Any) -> tuple[str, bytes]:
    """One seeded mutation of any value of `doc`: a new value, a deletion, an unknown key,
    a scaled or nudged number; or of its text (truncation, a byte flipped, raw literals)."""
    paths = leaves(doc)
    path = rng.choice(paths)
    old = get(doc, path)
    kind = rng.random()
    if kind < 0.08:  # the text itself
        raw = dumps(doc)
        how = rng.choice(["truncate", "flip", "literal"])
        if how == "truncate":
            return "truncated", raw[:rng.randrange(len(raw))]
        if how == "flip":
            i = rng.randrange(len(raw))
            return f"byte {i} flipped", raw[:i] + bytes([rng.randrange(256)]) + raw[i + 1:]
        lit = rng.choice([b"NaN", b"Infinity", b"-Infinity", b"1" + b"0" * 5000, b"1e400",
                          b"-0", b"1E-400", b"\"\\ud800\""])
        s = raw.decode()
        nums = [i for i, c in enumerate(s) if c.isdigit() and s[i - 1] in " [-"]
        if not nums:
            return "unchanged", raw
        i = rng.choice(nums)
        j = i
        while j < len(s) and (s[j].isdigit() or s[j] in ".eE-+"):
            j += 1
        return f"literal {lit[:12]!r}", s[:i].encode() + lit + s[j:].encode()
    if kind < 0.18 and path:
        return f"deleted {path}", dumps(put(doc, path, DELETE))
    if kind < 0.24 and isinstance(old, dict):
        return f"unknown key in {path}", dumps(put(doc, path, {**old, "bogus": 1}))
    if kind < 0.55 and isinstance(old, (int, float)) and not isinstance(old, bool):
        f = rng.choice([-1.0, 0.0, 0.5, 1.0001, 1.01, 2.0, 10.0, 1e3, 1e6])
        nudge = rng.choice([0.0, 1e-6, 1e-3, 0.01, 0.1])
        new = (old * f + nudge) if isinstance(old, float) else int(old * f + nudge * 1000)
        return f"{path} {old!r} -> {new!r}", dumps(put(doc, path, new))
    new = rng.choice(ODD_VALUES)
    return f"{path} -> {new!r}"[:120], dumps(put(doc, path, new))


def state_mutation(rng: random.Random, m: dict[str, Any]) -> tuple[str, bytes]:
    """A mutation aimed at the measured state's geometry, or a generic one."""
    m = copy.deepcopy(m)
    side = rng.choice(["left", "right"])
    f = m["fingers"][side]
    kind = rng.randrange(12)
    if kind == 0:  # the rotation: scaled, a row swapped (a reflection), noise of any size
        R = m["object_in_hand"]["R"]
        how = rng.choice(["scale", "swap", "noise"])
        if how == "scale":
            s = rng.choice([0.5, 0.99, 0.9999, 1.0001, 1.000001])
            R = [[x * s for x in row] for row in R]
        elif how == "swap":
            R = [R[1], R[0], R[2]]
        else:
            e = rng.choice([1e-7, 1e-5, 1e-3, 0.05, 0.5])
            R = [[x + rng.uniform(-e, e) for x in row] for row in R]
        m["object_in_hand"]["R"] = R
        return f"R {how}", dumps(m)
    if kind == 1:  # d anywhere from far inside to far outside the hand
        f["d"] = rng.choice([rng.uniform(-0.2, 0.3), rng.uniform(0.02, 0.13), 9.9, -9.9])
        return f"{side} d = {f['d']:.4g}", dumps(m)
    if kind == 2:
        f["z"] = rng.choice([rng.uniform(-0.1, 0.1), rng.uniform(-0.01, 0.01), 5.0])
        return f"{side} z = {f['z']:.4g}", dumps(m)
    if kind == 3:  # the footprint moved on or off its face
        dx, dy = rng.uniform(-0.05, 0.05), rng.choice([0.0, 0.005, 0.5, 3.0])
        f["footprint"] = [[x + dx, y + dy] for x, y in f.get("footprint") or [[0, 0]] * 3]
        return f"{side} footprint moved {dx:.3g}, {dy:.3g}", dumps(m)
    if kind == 4:  # a footprint of many points
        n = rng.choice([0, 1, 2, 3, 50, 256, 257, 1000, 20_000])
        f["footprint"] = [[rng.uniform(-0.02, 0.02), rng.uniform(0.0, 0.04)] for _ in range(n)]
        return f"{side} footprint of {n} points", dumps(m)
    if kind == 5:  # degenerate footprints: repeated, collinear, self-intersecting
        fp = rng.choice([[[0.0, 0.01]] * 5, [[0.0, 0.0], [0.01, 0.01], [0.02, 0.02]],
                         [[0.0, 0.0], [0.01, 0.02], [0.01, 0.0], [0.0, 0.02]]])
        f[rng.choice(["footprint", "points"])] = fp
        return f"{side} degenerate polygon", dumps(m)
    if kind == 6:  # the object anywhere from in the hand to 100 km away
        s = rng.choice([0.5, 1.5, 5.0, 50.0, 1e6])
        m["object_in_hand"]["position"] = [x * s for x in m["object_in_hand"]["position"]]
        return f"position x{s:g}", dumps(m)
    if kind == 7:
        f["theta"] = rng.choice([rng.uniform(-7, 7), rng.uniform(0.5, 2.6), 0.0, math.pi])
        return f"{side} theta = {f['theta']:.4g}", dumps(m)
    if kind == 8:
        f["face"] = rng.choice(["1", "2", "3", "4", "5", "6", "7", "0", "X", None, 3, ""])
        return f"{side} face = {f['face']!r}", dumps(m)
    if kind == 9:  # a pad lost contact
        m["fingers"][side] = {"face": None, "normal_force": 0.0, "n_points": 0,
                              "theta": f["theta"]}
        return f"{side} lost contact", dumps(m)
    if kind == 10:
        f["tilt_deg"] = rng.choice([0.0, 5.0, 45.0, 89.0, 91.0, 180.0, -1.0])
        return f"{side} tilt {f['tilt_deg']}", dumps(m)
    return generic_mutation(rng, m)


def test_fuzz_measured_states(cli: Cli, monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                              base_states: list[dict[str, Any]]) -> None:
    """N_STATES seeded mutations, half through a file and half through stdin, without and
    with a memory file: exit 0 or 2, within CASE_LIMIT_S each; some accepted, most refused."""
    rng = random.Random(29)
    counts = {0: 0, 2: 0}
    t_all, worst = time.perf_counter(), 0.0
    for i in range(N_STATES):
        what, raw = state_mutation(rng, rng.choice(base_states))
        args: list[Any] = [TASK, *FAST]
        if i % 3 == 0:
            args += ["--memory", tmp_path / "memory.json"]
        if i % 2:
            path = tmp_path / "state.json"
            path.write_bytes(raw)
            code, out, err, dt = run_next(cli, monkeypatch, [*args, "--state", path])
        else:
            code, out, err, dt = run_next(cli, monkeypatch, [*args, "--state", "-"], raw)
        assert_clean(code, out, err, dt, f"case {i}: {what}")
        counts[code] += 1
        worst = max(worst, dt)
    total = time.perf_counter() - t_all
    print(f"\nmeasured-state fuzz: {N_STATES} cases, {counts[0]} accepted, {counts[2]} "
          f"refused; {total:.2f} s in all, slowest {worst:.3f} s")
    assert counts[0] >= 20 and counts[2] >= N_STATES // 2  # both sides exercised


# -- impossible geometry, named ---------------------------------------------------------------
def _refused(cli: Cli, monkeypatch: pytest.MonkeyPatch, tmp_path: Path, raw: bytes,
             stdin: bool = False, limit_s: float = CASE_LIMIT_S) -> str:
    if stdin:
        code, out, err, dt = run_next(cli, monkeypatch, [TASK, "--state", "-"], raw)
    else:
        (tmp_path / "state.json").write_bytes(raw)
        code, out, err, dt = run_next(cli, monkeypatch, [TASK, "--state",
                                                         tmp_path / "state.json"])
    assert_clean(code, out, err, dt, "refused case")
    assert code == 2, out
    assert dt < limit_s, dt
    return err


def test_impossible_geometry_is_refused(cli: Cli, monkeypatch: pytest.MonkeyPatch,
                                        tmp_path: Path, plan_doc: dict[str, Any]) -> None:
    m0 = measured_from(plan_doc, plan_doc["start"])
    code, out, err, _ = run_next(cli, monkeypatch, [TASK, "--state", "-", *FAST], dumps(m0))
    assert code == 0, err  # the unmutated state is a state

    m = copy.deepcopy(m0)
    m["object_in_hand"]["R"][0] = [x * 0.9 for x in m["object_in_hand"]["R"][0]]
    assert "object_in_hand.R is not a rotation" in _refused(cli, monkeypatch, tmp_path,
                                                            dumps(m))
    m = copy.deepcopy(m0)
    R = m["object_in_hand"]["R"]
    m["object_in_hand"]["R"] = [R[1], R[0], R[2]]  # orthonormal, det -1
    assert "det R = -1" in _refused(cli, monkeypatch, tmp_path, dumps(m))

    m = copy.deepcopy(m0)
    m["fingers"]["left"]["d"] = 9.9
    assert "fingers.left.d = 9.9 m is outside the hand's range" in _refused(
        cli, monkeypatch, tmp_path, dumps(m))

    m = copy.deepcopy(m0)
    m["fingers"]["right"]["footprint"] = [[x + 2.0, y + 3.0]
                                          for x, y in m["fingers"]["right"]["footprint"]]
    assert re.search(r"fingers\.right\.footprint\.\d+ = \[.*\] is 3\.\d+ m off face 3",
                     _refused(cli, monkeypatch, tmp_path, dumps(m)))
    m = copy.deepcopy(m0)
    m["fingers"]["left"]["points"] = [[0.0, 1.5], [0.0, 1.6], [0.01, 1.6]]
    assert "m off face" in _refused(cli, monkeypatch, tmp_path, dumps(m))

    m = copy.deepcopy(m0)
    m["object_in_hand"]["position"] = [1e5, 0.0, 0.0]  # 100 km
    assert "object_in_hand.position is 1e+05 m from the hand" in _refused(
        cli, monkeypatch, tmp_path, dumps(m))
    m["fingers"]["left"] = {"face": None, "normal_force": 0.0, "n_points": 0, "theta": 1.0}
    assert "object_in_hand.position" in _refused(cli, monkeypatch, tmp_path, dumps(m))

    m = copy.deepcopy(m0)
    m["fingers"]["left"]["face"] = "3"  # faces away from the left pad by R
    assert "fingers.left" in _refused(cli, monkeypatch, tmp_path, dumps(m))


# the bound (no hang over 5 s), not a timing: the machines are shared and noisy (a
# loaded CI worker took 0.6 s for 20,000 points); what keeps it quick is the schema's bound
@pytest.mark.parametrize(("n", "limit_s"), [(20_000, CASE_LIMIT_S), (200_000, CASE_LIMIT_S)])
def test_huge_footprint_is_refused_quickly(cli: Cli, monkeypatch: pytest.MonkeyPatch,
                                           tmp_path: Path, plan_doc: dict[str, Any],
                                           n: int, limit_s: float) -> None:
    """Refused by the schema's bound, before any geometry (it took shapely 70-109 s and
    6.4 GB): the call's time is reading the JSON (0.45 MB: 7 ms; 4.5 MB: 0.2-0.3 s, measured
    on a loaded core)."""
    m = measured_from(plan_doc, plan_doc["start"])
    rng = random.Random(n)
    m["fingers"]["left"]["footprint"] = [[round(rng.uniform(-0.0125, 0.0125), 6),
                                          round(rng.uniform(0, 0.04), 6)] for _ in range(n)]
    raw = json.dumps(m).encode()
    for stdin in (False, True):
        err = _refused(cli, monkeypatch, tmp_path, raw, stdin=stdin, limit_s=limit_s)
        assert f"fingers.left.footprint: expected at most 256 entries, got {n}" in err


def test_stdin_has_the_limits_of_a_file(cli: Cli, monkeypatch: pytest.MonkeyPatch,
                                        tmp_path: Path, plan_doc: dict[str, Any]) -> None:
    text = dumps(measured_from(plan_doc, plan_doc["start"])).decode()
    dup = text.replace('"fingers": {', '"fingers": {"left": {}, ', 1).encode()
    for stdin in (True, False):
        assert "duplicate key 'left'" in _refused(cli, monkeypatch, tmp_path, dup, stdin)
        deep = b"[" * 200_000 + b"]" * 200_000
        assert "nested too deeply" in _refused(cli, monkeypatch, tmp_path, deep, stdin)
        nested = b'{"fingers": ' * 900 + b"1" + b"}" * 900  # parses; the schema refuses it
        _refused(cli, monkeypatch, tmp_path, nested, stdin)
        assert "NaN" in _refused(cli, monkeypatch, tmp_path,
                                 text.replace('"normal_force": 3.0', '"normal_force": NaN',
                                              1).encode(), stdin)
        assert "not UTF-8" in _refused(cli, monkeypatch, tmp_path, b'{"a": "\xff"}', stdin)
    monkeypatch.setattr(sys, "stdin", None)  # file descriptor 0 closed
    code, out, err = cli("next", TASK, "--state", "-")
    assert code == 2 and "stdin is closed" in err
    monkeypatch.setenv("VFTWIN_MAX_FILE_MB", "0.001")
    for stdin in (True, False):
        assert "larger than the limit" in _refused(cli, monkeypatch, tmp_path,
                                                   text.encode(), stdin)


# -- the memory file ---------------------------------------------------------------------------
@pytest.fixture
def memory_case(cli: Cli, monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                plan_doc: dict[str, Any]) -> tuple[dict[str, Any], Path, bytes]:
    """A real memory file after three steps of the plan (perfect measurements), and the
    measured state of the fourth call."""
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(plan_doc))
    mem = tmp_path / "memory.json"
    snaps = [plan_doc["start"]] + [s["after"] for s in plan_doc["steps"]]
    for snap in snaps[:3]:
        code, _, err, _ = run_next(cli, monkeypatch, ["--plan", plan, "--memory", mem,
                                                      "--state", "-"],
                                   dumps(measured_from(plan_doc, snap)))
        assert code == 0, err
    doc = json.loads(mem.read_text())
    assert doc["next_index"] == 3 and doc["executed"] == 3
    return doc, plan, dumps(measured_from(plan_doc, snaps[3]))


def memory_mutation(rng: random.Random, doc: dict[str, Any]) -> tuple[str, bytes]:
    """A mutation aimed at the memory's bookkeeping, or a generic one."""
    kind = rng.randrange(8)
    if kind == 0:
        v = rng.choice([-1, -10**9, len(doc["steps"]) + 1, 10**12, 1.5, "2", None, True, 0, 3])
        return f"next_index = {v!r}", dumps({**doc, "next_index": v})
    if kind == 1:
        k = rng.choice(["executed", "replans"])
        v = rng.choice([-1, 0, 1, 2, 4, 100, 2.5, "3"])
        return f"{k} = {v!r}", dumps({**doc, k: v})
    if kind == 2:
        i = rng.randrange(len(doc["steps"]))
        steps = copy.deepcopy(doc["steps"])
        how = rng.choice(["drop", "swap", "index", "face"])
        if how == "drop":
            del steps[i]
        elif how == "swap":
            j = rng.randrange(len(steps))
            steps[i], steps[j] = steps[j], steps[i]
        elif how == "index":
            steps[i]["index"] = rng.choice([-1, i + 1, 10**6])
        else:
            steps[i]["after"]["state"]["left_face"] = rng.choice(["9", "Z", "3"])
        return f"steps {how} {i}", dumps({**doc, "steps": steps})
    if kind == 3:
        d = copy.deepcopy(doc["decisions"])
        how = rng.choice(["drop", "action", "executed", "deep", "extra"])
        if how == "drop":
            d.pop()
        elif how == "action":
            d[0]["action"] = rng.choice(["jump", "", None, "stop"])
        elif how == "executed":
            d[-1]["executed"] = rng.choice([-1, 0, 7])
        elif how == "deep":  # written as text: json.dumps itself recurses
            k = rng.choice([50, 100, 2000, 100_000])
            d[0]["estimate"] = "DEEP"
            return (f"decisions nested {k} deep", dumps({**doc, "decisions": d}).replace(
                b'"DEEP"', b"[" * k + b"1" + b"]" * k))
        else:
            d[0]["note"] = {"nan": float("nan")}
        return f"decisions {how}", dumps({**doc, "decisions": d})
    if kind == 4:
        k = rng.choice(["schema", "task"])
        v = rng.choice(["vftwin-controller/2", "square_prism/1", "", None, 7])
        return f"{k} = {v!r}", dumps({**doc, k: v})
    if kind == 5:
        exp = copy.deepcopy(doc["expected"])
        how = rng.choice(["null", "other", "distal", "face"])
        if how == "null":
            exp = None
        elif how == "other":
            exp = copy.deepcopy(doc["steps"][0]["after"])
        elif how == "distal":
            exp["state"]["distal"] = rng.choice([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2, 0, 0]])
        else:
            exp["state"]["right_face"] = "99"
        return f"expected {how}", dumps({**doc, "expected": exp})
    if kind == 6:
        v = rng.choice([-1.0, float("nan"), 1e30, "0", None])
        k = rng.choice(["planning_time_s", "cost_executed", "last_replan_cost"])
        return f"{k} = {v!r}", dumps({**doc, k: v})
    return generic_mutation(rng, doc)


def test_fuzz_memory_files(cli: Cli, monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                           memory_case: tuple[dict[str, Any], Path, bytes]) -> None:
    """N_MEMORIES seeded mutations of a real memory file, each read by the next call: exit 0
    or 2 within CASE_LIMIT_S; a refused file is left as it was."""
    doc, plan, state = memory_case
    rng = random.Random(2929)
    counts = {0: 0, 2: 0}
    t_all, worst = time.perf_counter(), 0.0
    mem = tmp_path / "fuzzed-memory.json"
    for i in range(N_MEMORIES):
        what, raw = memory_mutation(rng, doc)
        mem.write_bytes(raw)
        code, out, err, dt = run_next(cli, monkeypatch, ["--plan", plan, "--memory", mem,
                                                         "--state", "-", *FAST], state)
        assert_clean(code, out, err, dt, f"memory case {i}: {what}")
        if code == 2:
            assert mem.read_bytes() == raw  # refused: not rewritten
        counts[code] += 1
        worst = max(worst, dt)
    total = time.perf_counter() - t_all
    print(f"\nmemory fuzz: {N_MEMORIES} cases, {counts[0]} accepted, {counts[2]} refused; "
          f"{total:.2f} s in all, slowest {worst:.3f} s")
    assert counts[0] >= 5 and counts[2] >= N_MEMORIES // 2


def test_bad_memory_is_refused_naming_file_and_field(
        cli: Cli, monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
        memory_case: tuple[dict[str, Any], Path, bytes]) -> None:
    doc, plan, state = memory_case
    mem = tmp_path / "bad-memory.json"
    cases = [({**doc, "next_index": -1}, "next_index: expected an integer >= 0"),
             ({**doc, "next_index": len(doc["steps"]) + 1}, "next_index:"),
             ({**doc, "next_index": "3"}, "next_index:"),
             ({**doc, "executed": 2}, "executed:"),
             ({**doc, "replans": -1}, "replans:"),
             ({**doc, "steps": "none"}, "steps: expected a list"),
             ({**doc, "bogus": 1}, "unknown key 'bogus'"),
             ({**doc, "task": "square_prism/1"}, "memory is for task 'square_prism/1'")]
    exp = copy.deepcopy(doc["expected"])
    exp["state"]["distal"] = [0.0, 0.0, 0.0]
    steps = copy.deepcopy(doc["steps"])
    steps[doc["next_index"] - 1]["after"] = exp  # still the prediction of the last step
    cases.append(({**doc, "expected": exp, "steps": steps},
                  "expected.state.distal: not a unit vector (length 0)"))
    steps = copy.deepcopy(doc["steps"])
    steps[5]["after"]["state"]["right_face"] = steps[5]["after"]["state"]["left_face"]
    cases.append(({**doc, "steps": steps}, "steps.5.after.state: faces"))
    for bad, field in cases:
        mem.write_text(json.dumps(bad))
        code, out, err, dt = run_next(cli, monkeypatch, ["--plan", plan, "--memory", mem,
                                                         "--state", "-"], state)
        assert_clean(code, out, err, dt, field)
        assert code == 2 and str(mem) in err and field in err, err
    mem.write_text(json.dumps(doc))  # the real one: accepted, and updated
    code, out, err, _ = run_next(cli, monkeypatch, ["--plan", plan, "--memory", mem,
                                                    "--state", "-"], state)
    assert code == 0, err
    assert json.loads(mem.read_text())["executed"] == 4


# -- two drivers, one memory file --------------------------------------------------------------
DRIVER = """
import sys, time
from pathlib import Path
from vftwin.cli.main import main
plan, state, mem, n, me = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]
Path(mem + ".ready-" + me).touch()  # imported; the calls start together, on "go"
while not Path(mem + ".go").exists():
    time.sleep(0.005)
for _ in range(n):
    code = main(["next", "--plan", plan, "--state", state, "--memory", mem,
                 "--planning-budget", "0"])
    if code != 0:
        sys.exit(code)
"""


def test_concurrent_updates_of_one_memory_file_are_not_lost(
        tmp_path: Path, plan_doc: dict[str, Any]) -> None:
    """Two processes, N calls each on one memory file: 2 N decisions recorded, each call's
    memory read back whole (a torn or interleaved file would be refused: exit 2)."""
    n = 15
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(plan_doc))
    state = tmp_path / "state.json"
    state.write_bytes(dumps(measured_from(plan_doc, plan_doc["start"])))
    mem = tmp_path / "memory.json"
    procs = [subprocess.Popen([sys.executable, "-c", DRIVER, str(plan), str(state), str(mem),
                               str(n), str(i)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True) for i in range(2)]
    deadline = time.monotonic() + 60
    while not all(Path(f"{mem}.ready-{i}").exists() for i in range(2)):
        assert time.monotonic() < deadline and all(p.poll() is None for p in procs)
        time.sleep(0.01)
    Path(f"{mem}.go").touch()
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
    doc = json.loads(mem.read_text())
    assert len(doc["decisions"]) == 2 * n
    assert doc["executed"] == sum(d["action"] == "step" for d in doc["decisions"])
