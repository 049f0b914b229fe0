"""tools/bench_planner.py: random objects, the paper comparison, and an OMPL log that parses
back with the grammar of OMPL's benchmarking docs ("The benchmark logfile format")."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from tests.tool_loader import load_tool

FLOAT = r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?"
INT = r"[-+]?\d+"


def _bench():
    return load_tool("bench_planner")


class Lines:
    def __init__(self, text: str) -> None:
        assert text.endswith("\n"), "every line ends with EOL"
        self.lines = text[:-1].split("\n")
        self.i = 0

    def peek(self) -> str | None:
        return self.lines[self.i] if self.i < len(self.lines) else None

    def take(self, pattern: str) -> re.Match:
        line = self.peek()
        assert line is not None, f"expected {pattern!r}, got end of file"
        m = re.fullmatch(pattern, line)
        assert m, f"line {self.i + 1}: {line!r} does not match {pattern!r}"
        self.i += 1
        return m

    def multi_line_string(self) -> list[str]:
        self.take(r"<<<\|")
        out = []
        while self.peek() != "|>>>":
            out.append(self.take(r".+").group(0))
        self.take(r"\|>>>")
        return out


def parse_ompl_log(text: str) -> dict:
    """A parser for OMPL's benchmark log grammar (EBNF in OMPL's benchmark docs)."""
    p = Lines(text)
    doc: dict = {}
    if re.fullmatch(r"\S+ version \S+", p.peek() or ""):
        doc["version"] = p.take(r"(\S+) version (\S+)").groups()
    doc["experiment"] = p.take(r"Experiment (\S+)").group(1)
    m = re.fullmatch(rf"({INT}) experiment properties", p.peek() or "")
    if m:
        p.take(m.re.pattern)
        doc["exp_properties"] = dict(
            p.take(rf"(\S+) (?:INTEGER|REAL|BOOLEAN)=({FLOAT})").group(1, 2)
            for _ in range(int(m.group(1)))
        )
    doc["host"] = p.take(r"Running on (\S+)").group(1)
    doc["date"] = p.take(r"Starting at (\S+)").group(1)
    doc["setup"] = p.multi_line_string()
    if p.peek() == "<<<|":
        doc["cpuinfo"] = p.multi_line_string()
    doc["seed"] = int(p.take(rf"({INT}) is the random seed").group(1))
    doc["time_limit"] = float(p.take(rf"({FLOAT}) seconds per run").group(1))
    doc["memory_limit"] = float(p.take(rf"({FLOAT}) MB per run").group(1))
    m = re.fullmatch(rf"({INT}) runs per planner", p.peek() or "")
    if m:
        doc["num_runs"] = int(p.take(m.re.pattern).group(1))
    doc["total_time"] = float(p.take(rf"({FLOAT}) seconds spent to collect the data").group(1))
    m = re.fullmatch(rf"({INT}) enum type", p.peek() or "")
    if m:
        p.take(m.re.pattern)
        doc["enums"] = [
            p.take(r"[^|]+(\|[^|]+)+").group(0).split("|") for _ in range(int(m.group(1)))
        ]
    n_planners = int(p.take(rf"({INT}) planners").group(1))
    doc["planners"] = {}
    data = rf"({FLOAT}|inf|nan|)"
    for _ in range(n_planners):
        name = p.take(r"(\S.*)").group(1)
        n_common = int(p.take(rf"({INT}) common properties").group(1))
        common = dict(p.take(r"(.+) = (.*)").groups() for _ in range(n_common))
        n_props = int(p.take(rf"({INT}) properties for each run").group(1))
        props = [p.take(r"(.+) (BOOLEAN|INTEGER|REAL)").groups() for _ in range(n_props)]
        n_runs = int(p.take(rf"({INT}) runs").group(1))
        runs = []
        for _ in range(n_runs):
            line = p.take(rf"({data}; )+").group(0)
            vals = line.split("; ")[:-1]
            assert len(vals) == n_props
            run = {}
            for (pname, ptype), v in zip(props, vals, strict=True):
                if v == "":
                    run[pname] = None
                elif ptype == "BOOLEAN":
                    assert v in ("0", "1"), v
                    run[pname] = v == "1"
                elif ptype == "INTEGER":
                    assert re.fullmatch(INT, v), v
                    run[pname] = int(v)
                else:
                    run[pname] = float(v)
            runs.append(run)
        p.take(r"\.")
        doc["planners"][name] = {"common": common, "properties": props, "runs": runs}
    assert p.peek() is None, f"trailing text at line {p.i + 1}"
    return doc


@pytest.fixture(scope="module")
def random_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("bench")
    log, js = d / "bench.log", d / "bench.json"
    rc = _bench().main([
        # the reference model: under physics Dijkstra cannot exhaust one of these infeasible
        # tasks in 5 s (A* + unfold proves it infeasible at once)
        "--random", "6", "--seed", "5", "--objects", "2", "--time-limit", "60", "--no-rss",
        "--model", "reference",
        "--configs", "astar+unfold(w=1)", "dijkstra+zero(w=1)",
        "--ompl-log", str(log), "--json", str(js),
    ])
    assert rc == 0
    return json.loads(js.read_text()), log.read_text()


def test_ompl_log_parses_with_the_grammar(random_run):
    out, text = random_run
    doc = parse_ompl_log(text)
    assert set(doc["planners"]) == {"vftwin_astar+unfold_w1", "vftwin_dijkstra+zero_w1"}
    assert doc["num_runs"] == 6 and doc["seed"] == 5
    assert doc["enums"] == [["status", "solved", "partial", "infeasible"]]
    tasks = [ln.split(" = ")[1] for ln in doc["setup"]]
    rows = {(r["config"], r["task"]): r for r in out["rows"]}
    for name, cfg in (("vftwin_astar+unfold_w1", "astar+unfold(w=1)"),
                      ("vftwin_dijkstra+zero_w1", "dijkstra+zero(w=1)")):
        pl = doc["planners"][name]
        assert [n for n, _ in pl["properties"]][:4] == ["time", "solved", "status", "cost"]
        assert len(pl["runs"]) == 6
        for run in pl["runs"]:
            row = rows[(cfg, tasks[run["task"]])]
            assert run["time"] == pytest.approx(row["time_s"])
            assert run["solved"] == (row["status"] == "solved")
            assert doc["enums"][0][1 + run["status"]] == row["status"]
            assert run["expansions"] == row["expanded"]
            assert (run["cost"] is None) == (not run["solved"])


def test_random_objects_are_decided_and_astar_equals_dijkstra(random_run):
    out, _ = random_run
    assert out["n"] == 6 and out["objects"] == 2
    by = {}
    for r in out["rows"]:
        by.setdefault(r["task"], {})[r["config"]] = r
    assert len(by) == 6
    for runs in by.values():
        a, d = runs["astar+unfold(w=1)"], runs["dijkstra+zero(w=1)"]
        assert a["status"] == d["status"] != "partial"
        if a["status"] == "solved":
            assert a["cost"] == d["cost"]
    fams = {r["family"] for r in out["rows"]}
    assert fams == {"box", "regular_prism"}


def test_the_random_run_checks_astar_against_dijkstra(random_run):
    out, _ = random_run
    ag = out["agreement"]
    assert ag["target"] == "astar+unfold(w=1)" and ag["baseline"] == "dijkstra+zero(w=1)"
    c = ag["per_family"]["all"]
    assert c["tasks"] == 6 and c["agree"] + c["undecided"] + len(ag["disagreements"]) == 6
    assert set(ag["per_family"]) == {"box", "regular_prism", "all"}


def test_agreement_counts_false_infeasibles_and_costlier_plans():
    bench = _bench()
    a, d = "astar+unfold(w=1)", "dijkstra+zero(w=1)"

    def row(task, config, status, cost, fam="box"):
        return {"task": task, "family": fam, "config": config, "status": status, "cost": cost}

    rows = [row("o/1", a, "infeasible", 0.0), row("o/1", d, "solved", 15.0),
            row("o/2", a, "solved", 18.0), row("o/2", d, "solved", 15.0),
            row("o/3", a, "solved", 4.0), row("o/3", d, "solved", 4.0),
            row("p/1", a, "infeasible", 0.0, "scanned"), row("p/1", d, "infeasible", 0.0,
                                                              "scanned"),
            row("p/2", a, "solved", 3.0, "scanned"), row("p/2", d, "partial", 9.0, "scanned")]
    ag = bench.agreement(rows)
    box, sc, al = (ag["per_family"][k] for k in ("box", "scanned", "all"))
    assert (box["false_infeasible"], box["costlier"], box["agree"]) == (1, 1, 1)
    assert (sc["agree"], sc["undecided"], sc["compared"]) == (1, 1, 1)
    assert al["tasks"] == 5 and al["compared"] == 4
    assert [(x["task"], x["kind"]) for x in ag["disagreements"]] == [
        ("o/1", "false_infeasible"), ("o/2", "costlier")]
    assert bench.agreement([r for r in rows if r["config"] == a]) is None


def test_paper_mode_compares_with_the_authors_planner(tmp_path):
    js = tmp_path / "paper.json"
    rc = _bench().main([
        "--tasks", "rectangular_prism_small/1", "--repeats", "3", "--model", "reference",
        "--configs", "astar+unfold(w=1)", "--json", str(js),
    ])
    assert rc == 0
    out = json.loads(js.read_text())
    a = out["authors_planner"]
    assert a["tasks"] == 1 and a["source"].endswith("paper_tasks.json")
    assert a["speedup_first"]["median"] > 0 and a["speedup_warm"]["median"] > 0
    row = out["rows"][0]
    assert row["status"] == "solved" and row["cost"] == 3.0
    assert row["warm_s"] is not None
    assert not any(x.endswith(":disk") for x in row["first_reused"])  # an empty disk cache
    # a new process with the disk cache this run filled: its first plan came from disk
    dw = a["disk_warm_process"]
    assert dw["from_disk"] == 1 and dw["rows"][0]["cost"] == 3.0
    assert dw["speedup_first"]["median"] > 0 and dw["speedup_warm"]["median"] > 0
    assert not Path(a["disk_cache"]["folder"]).exists()  # the run's own folder, removed


def test_the_truncated_triangle_has_unequal_opposite_faces():
    """The opt-in family (--families truncated_triangle): three parallel pairs of unequal
    widths whose opposite faces differ in length."""
    import math

    from vftwin.planner import bench_objects as bo

    ring = bo.truncated_triangle_ring(0.045, (0.004, 0.008, 0.012))
    edges = [ring[(i + 1) % 6] - ring[i] for i in range(6)]
    lengths = [float(math.hypot(*e)) for e in edges]
    widths = []
    for i in range(3):  # edge i and edge i + 3 are antiparallel
        a, b = edges[i] / lengths[i], edges[i + 3] / lengths[i + 3]
        assert float(a @ b) == pytest.approx(-1.0, abs=1e-12)
        n = (a[1], -a[0])
        widths.append(abs(float((ring[i + 3] - ring[i]) @ n)))
        assert abs(lengths[i] - lengths[i + 3]) > 0.01
    assert len({round(w, 6) for w in widths}) == 3
    assert "truncated_triangle" not in bo.FAMILIES  # default draws unchanged
