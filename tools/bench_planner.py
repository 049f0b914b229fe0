"""Planner benchmark: the paper's tasks, or random objects nobody tuned for; a table and JSON.

    python tools/bench_planner.py [--repeats 5] [--tasks T ...] [--json out.json]
    python tools/bench_planner.py --random 200 --seed 1 [--objects 25] [--json out.json]
    ... [--ompl-log results.log]   (OMPL's benchmark log format, for Planner Arena)

`time_s` is what the planner reports for a task: everything done for it that was not reused
(catalog parsing, problem construction, heuristic preparation, search), never the Python
start-up or the imports (done once before anything is timed). Paper tasks are timed three
ways per configuration: `cold` (every cache cleared before the plan: nothing reused),
`first` (the task's first plan in this process, after the tasks before it: what a session
sees) and `warm` (the median of the repeats after that: what a re-planning controller sees);
`median` is the median of all of a task's plans, its first included. The planner's disk cache
(vftwin/planner/disk_cache.py) starts empty in a folder of the run's own (`--cache-dir` to
give one); then a new process plans every task again with astar + unfold and that folder warm
from this run (`--no-disk-rerun` skips it): the table gives each task's first plan and its
warm plans both ways, as ratios to the authors' planner.
Times are quoted as ratios against baselines measured in the same run (Dijkstra over the same
model; the authors' planner's times from paper_tasks.json, measured on this kind of machine)
because this machine is shared and noisy.

Random mode (`--random N --seed S`) authors max(20, N / 10) objects of five families (boxes,
regular and irregular convex prisms, rounded prisms, hulls of noisy point clouds) with sizes in
0.1 mm steps, random goal regions and off-lattice start grasps (vftwin/planner/bench_objects.py)
and plans every task with every configuration. It prints, per family and configuration:
decided (solved or infeasible), partial, median and worst time_s, expansions, and for solved
tasks the cost against Dijkstra's; then astar + unfold checked against Dijkstra on every task
(status and cost: false infeasibles, costlier plans, per family, each one listed; JSON
`agreement`). The peak RSS of the worst astar+unfold task is measured by
planning it again alone in a fresh process.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("VFTWIN_PLUGINS", "none")

from vftwin.model.catalog import Catalog  # noqa: E402
from vftwin.planner import disk_cache, reuse  # noqa: E402
from vftwin.planner.api import make_problem, solve  # noqa: E402
from vftwin.plugins import registry  # noqa: E402

CONFIGS = [
    ("astar", "unfold", 1.0),
    ("dijkstra", "zero", 1.0),
    ("weighted-astar", "unfold", 2.0),
    ("greedy", "unfold", 1.0),
    ("weighted-astar", "paper", 100.0),  # what the authors' code ran
]
BASELINE = ("dijkstra", "zero", 1.0)
TARGET = ("astar", "unfold", 1.0)
PAPER_FILES = [ROOT / "tests" / "data" / "paper_tasks.json", ROOT.parent / "shared" / "bench"
               / "paper_tasks.json", Path("/work/shared/bench/paper_tasks.json")]


def cname(c: tuple[str, str, float]) -> str:
    return f"{c[0]}+{c[1]}(w={c[2]:g})"


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def run(problem_of, config, time_limit: float) -> dict[str, Any]:
    strat, heur, w = config
    t0 = time.perf_counter()
    r = solve(
        problem_of(), strategy=strat, heuristic=heur, weight=w, started=t0, time_limit=time_limit
    )
    out = {
        "status": r.status,
        "cost": r.cost,
        "expanded": r.stats["expanded"],
        "generated": r.stats["generated"],
        "time_s": r.stats["time_s"],
        "reused": r.stats.get("reused", []),
    }
    if r.status != "solved" and r.message:  # why: for the agreement check's listing
        out["message"] = r.message[:400]
    return out


def authors_times() -> tuple[dict[str, float], str | None]:
    for f in PAPER_FILES:
        if f.is_file():
            doc = json.loads(f.read_text())
            return {
                t["id"]: float(t["reference"]["plan_time_s"])
                for t in doc.get("tasks", [])
                if (t.get("reference") or {}).get("plan_time_s") is not None
            }, str(f)
    return {}, None


def ratio_stats(xs: list[float]) -> dict[str, float | None]:
    return {
        "median": statistics.median(xs) if xs else None,
        "min": min(xs) if xs else None,
        "max": max(xs) if xs else None,
    }


# -- the paper's tasks ---------------------------------------------------------------------
def paper_mode(a: argparse.Namespace, configs: list) -> tuple[dict, list[str], dict]:
    # the disk cache (vftwin/planner/disk_cache.py): an empty folder of its own, unless
    # given; a second process then plans every task again with that folder warm
    if a.cache_dir is not None:
        return _paper_mode(a, configs)
    a.cache_dir = Path(tempfile.mkdtemp(prefix="vftwin-bench-cache-"))
    try:
        return _paper_mode(a, configs)
    finally:
        shutil.rmtree(a.cache_dir, ignore_errors=True)


def _paper_mode(a: argparse.Namespace, configs: list) -> tuple[dict, list[str], dict]:
    cat = Catalog()
    tasks = a.tasks or cat.task_ids()
    authors, source = authors_times()
    rows, per_planner = [], {cname(c): [] for c in configs}
    old_dir = os.environ.get(disk_cache.ENV_DIR)
    os.environ[disk_cache.ENV_DIR] = str(a.cache_dir)
    try:
        return _paper_tasks(a, configs, tasks, authors, source, rows, per_planner)
    finally:
        reuse.flush()  # into the run's folder, before it is removed
        if old_dir is None:
            os.environ.pop(disk_cache.ENV_DIR, None)
        else:
            os.environ[disk_cache.ENV_DIR] = old_dir


def _time_paper_tasks(a: argparse.Namespace, configs: list, tasks: list[str], authors: dict,
                      rows: list, per_planner: dict) -> None:
    """Every task with every configuration: its first plan in this process and the warm
    repeats, appended to `rows` and `per_planner`."""
    reuse.clear()
    for ti, tid in enumerate(tasks):
        for c in configs:
            first = run(lambda t=tid: make_problem(t, model=a.model), c, a.time_limit)
            warm = [run(lambda t=tid: make_problem(t, model=a.model), c, a.time_limit)["time_s"]
                    for _ in range(max(0, a.repeats - 1))]
            rows.append({"task": tid, "config": cname(c), "status": first["status"],
                         "cost": first["cost"], "expanded": first["expanded"],
                         "first_s": first["time_s"], "first_reused": first["reused"],
                         "warm_s": statistics.median(warm) if warm else None,
                         "median_s": statistics.median([first["time_s"], *warm]),
                         "authors_s": authors.get(tid)})
            per_planner[cname(c)].append({**first, "task_index": ti})
            log(f"{tid:28s} {cname(c):28s} {first['status']:10s} cost={first['cost']:<6g} "
                f"exp={first['expanded']:<7d} first={first['time_s'] * 1e3:8.2f} ms"
                + (f" warm={statistics.median(warm) * 1e3:7.3f} ms" if warm else ""))


def _cold_times(a: argparse.Namespace, tasks: list[str]) -> dict[str, float]:
    """astar+unfold on every task with every cache cleared first (nothing reused at all)."""
    cold = {}
    reuse.flush()  # what the disk cache lacks, written before it is switched off
    disk_cache.switch_off()
    for tid in tasks if not a.disk_child else ():
        reuse.clear()
        cold[tid] = run(lambda t=tid: make_problem(t, model=a.model), TARGET,
                        a.time_limit)["time_s"]
    disk_cache.switch_off(False)
    return cold


def _paper_summary(rows: list, configs: list) -> dict[str, Any]:
    """Per configuration: solved, first-plan and warm medians and worsts, ratio to Dijkstra."""
    summary = {}
    base = {r["task"]: r for r in rows if r["config"] == cname(BASELINE)}
    for c in configs:
        sel = [r for r in rows if r["config"] == cname(c)]
        s = {
            "solved": sum(r["status"] == "solved" for r in sel),
            "tasks": len(sel),
            "first_median_s": statistics.median(r["first_s"] for r in sel),
            "first_worst_s": max(r["first_s"] for r in sel),
        }
        if all(r["warm_s"] is not None for r in sel):
            s["warm_median_s"] = statistics.median(r["warm_s"] for r in sel)
            s["warm_worst_s"] = max(r["warm_s"] for r in sel)
        if base:
            s["first_ratio_to_dijkstra_median"] = statistics.median(
                r["first_s"] / base[r["task"]]["first_s"] for r in sel)
        summary[cname(c)] = s
    return summary


def _paper_tasks(a: argparse.Namespace, configs: list, tasks: list[str], authors: dict,
                 source: str | None, rows: list, per_planner: dict
                 ) -> tuple[dict, list[str], dict]:
    disk_before = len(list(Path(a.cache_dir).glob("*.pickle")))
    _time_paper_tasks(a, configs, tasks, authors, rows, per_planner)
    cold = _cold_times(a, tasks)
    summary = _paper_summary(rows, configs)
    tgt = [r for r in rows if r["config"] == cname(TARGET) and r["authors_s"]]
    authors_cmp = {
        "source": source,
        "tasks": len(tgt),
        "authors_median_s": statistics.median(r["authors_s"] for r in tgt) if tgt else None,
        "speedup_median": ratio_stats([r["authors_s"] / r["median_s"] for r in tgt]),
        "speedup_first": ratio_stats([r["authors_s"] / r["first_s"] for r in tgt]),
        "speedup_cold": ratio_stats([r["authors_s"] / cold[r["task"]] for r in tgt if cold]),
        "speedup_warm": ratio_stats([r["authors_s"] / r["warm_s"] for r in tgt if r["warm_s"]]),
        "cold_median_s": statistics.median(cold.values()) if cold else None,
        "cold_worst_s": max(cold.values()) if cold else None,
        "disk_cache": {"folder": str(a.cache_dir), "files_before": disk_before},
    }
    if not cold:
        authors_cmp["speedup_cold"] = ratio_stats([])
    print(f"\n{'configuration':30s} {'solved':>7s} {'first ms':>9s} {'worst':>9s} "
          f"{'warm ms':>9s} {'worst':>9s} {'x dijkstra':>10s}")
    for k, v in summary.items():
        print(f"{k:30s} {v['solved']:>3d}/{v['tasks']:<3d} {v['first_median_s'] * 1e3:9.2f} "
              f"{v['first_worst_s'] * 1e3:9.2f} {v.get('warm_median_s', float('nan')) * 1e3:9.3f} "
              f"{v.get('warm_worst_s', float('nan')) * 1e3:9.3f} "
              f"{v.get('first_ratio_to_dijkstra_median', float('nan')):10.3f}")
    if tgt and cold:
        sm, sf, sc, sw = (authors_cmp[k] for k in
                          ("speedup_median", "speedup_first", "speedup_cold", "speedup_warm"))
        print(f"authors' planner: median {authors_cmp['authors_median_s']:.2f} s per task over "
              f"{len(tgt)} tasks; astar+unfold is faster by a median {sm['median']:.0f}x "
              f"(min {sm['min']:.0f}x) over the {a.repeats} plans of a task (its first "
              f"included); {sf['median']:.0f}x (min {sf['min']:.0f}x) first plan only, "
              f"{sc['median']:.0f}x (min {sc['min']:.0f}x) cold (nothing reused), "
              f"{sw['median'] or float('nan'):.0f}x (min {sw['min'] or float('nan'):.0f}x) warm")
    if tgt and cname(TARGET) in summary and not a.disk_child and not a.no_disk_rerun:
        authors_cmp["disk_warm_process"] = disk_warm_process(a, tasks, authors)
    s_cold = authors_cmp["speedup_first"]
    if tgt and cname(TARGET) in summary and not a.disk_child:
        print(f"\n{'astar+unfold vs the authors':34s} {'first ms':>9s} {'x authors':>10s} "
              f"{'min x':>7s} {'warm ms':>9s} {'x authors':>10s} {'min x':>7s}")
        rows_t = [r for r in rows if r["config"] == cname(TARGET)]
        lines = [("this process, disk cache empty", rows_t, s_cold, authors_cmp["speedup_warm"])]
        dw = authors_cmp.get("disk_warm_process")
        if dw:
            lines.append(("new process, disk cache warm", dw["rows"], dw["speedup_first"],
                          dw["speedup_warm"]))
        for label, rs, sf, sw in lines:
            print(f"{label:34s} {statistics.median(r['first_s'] for r in rs) * 1e3:9.2f} "
                  f"{sf['median']:10.0f} {sf['min']:7.0f} "
                  f"{statistics.median(r['warm_s'] or r['first_s'] for r in rs) * 1e3:9.3f} "
                  f"{sw['median'] or float('nan'):10.0f} {sw['min'] or float('nan'):7.0f}")
    return ({"mode": "paper", "repeats": a.repeats, "summary": summary,
             "authors_planner": authors_cmp, "cold_s": cold, "rows": rows},
            tasks, per_planner)


def disk_warm_process(a: argparse.Namespace, tasks: list[str], authors: dict) -> dict:
    """Every task planned again (astar + unfold) in a new process whose disk cache is the
    folder this process filled: each task's first plan there, and its warm plans."""
    reuse.flush()
    with tempfile.TemporaryDirectory() as tmp:
        js = Path(tmp) / "child.json"
        cmd = [sys.executable, str(Path(__file__).resolve()), "--disk-child", "--tasks", *tasks,
               "--repeats", str(a.repeats), "--configs", cname(TARGET), "--time-limit",
               str(a.time_limit), "--cache-dir", str(a.cache_dir), "--json", str(js),
               "--model", a.model]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        child = json.loads(js.read_text())
    rows = [r for r in child["rows"] if r["config"] == cname(TARGET)]
    tgt = [r for r in rows if authors.get(r["task"])]
    return {
        "command": " ".join(cmd[1:]),
        "first_median_s": statistics.median(r["first_s"] for r in rows),
        "first_worst_s": max(r["first_s"] for r in rows),
        "warm_median_s": statistics.median(r["warm_s"] or r["first_s"] for r in rows),
        "from_disk": sum(any(x.endswith(":disk") for x in r["first_reused"]) for r in rows),
        "heuristic_from_disk": sum(f"heuristic:{TARGET[1]}:disk" in r["first_reused"]
                                   for r in rows),
        "speedup_first": ratio_stats([authors[r["task"]] / r["first_s"] for r in tgt]),
        "speedup_warm": ratio_stats([authors[r["task"]] / r["warm_s"] for r in tgt
                                     if r["warm_s"]]),
        "rows": rows,
    }


# -- random objects ------------------------------------------------------------------------
def author_random_objects(a: argparse.Namespace, hand: Any) -> list[tuple[str, dict]]:
    """(family, object spec with its tasks) of every random object of the run."""
    import numpy as np

    from vftwin.planner import bench_objects as bo

    rng = np.random.default_rng(a.seed)
    n_obj = a.objects or max(20, -(-a.random // 10))
    per = [a.random // n_obj + (1 if i < a.random % n_obj else 0) for i in range(n_obj)]
    t_author = time.perf_counter()
    objects = bo.random_specs(n_obj, per, rng, hand, a.families or bo.FAMILIES, log)
    log(f"authored {n_obj} objects in {time.perf_counter() - t_author:.1f} s")
    return objects


def plan_random_tasks(objects: list[tuple[str, dict]], configs: list, hand: Any,
                      time_limit: float, model: str = "physics"
                      ) -> tuple[list[dict], list[str], dict]:
    """(one row per task and configuration, task ids, runs per planner for the OMPL log)."""
    from vftwin.model.objects import object_from_spec
    from vftwin.planner.problem import build_problem

    rows, tasks, per_planner = [], [], {cname(c): [] for c in configs}
    reuse.clear()
    for fam, spec in objects:
        obj = object_from_spec(json.loads(json.dumps(spec)))
        for tname, task in obj.tasks.items():
            tid = f"{obj.name}/{tname}"
            tasks.append(tid)
            for c in configs:
                r = run(lambda o=obj, t=task: build_problem(o, t, hand, model=model), c,
                        time_limit)
                rows.append({"task": tid, "family": fam, "config": cname(c), **r})
                per_planner[cname(c)].append({**r, "task_index": len(tasks) - 1})
            tgt = rows[-len(configs)]
            log(f"{tid:28s} {tgt['status']:10s} cost={tgt['cost']:<6g} "
                f"exp={tgt['expanded']:<7d} {tgt['time_s'] * 1e3:8.2f} ms")
    return rows, tasks, per_planner


def summarise_random(rows: list[dict], configs: list) -> dict[str, Any]:
    """Per family (and all) and configuration: decided, partial, times, expansions, costs
    against Dijkstra's on the tasks both solved."""
    from vftwin.planner import bench_objects as bo

    summary: dict[str, Any] = {}
    base = {r["task"]: r for r in rows if r["config"] == cname(BASELINE)}
    for fam in [*dict.fromkeys([*bo.FAMILIES, *(r["family"] for r in rows)]), "all"]:
        for c in configs:
            sel = [r for r in rows if r["config"] == cname(c) and fam in ("all", r["family"])]
            if not sel:
                continue
            solved = [r for r in sel if r["status"] == "solved"]
            both = [r for r in solved if base and base[r["task"]]["status"] == "solved"]
            ratios = [r["cost"] / base[r["task"]]["cost"] for r in both if base[r["task"]]["cost"]]
            summary[f"{fam} {cname(c)}"] = {
                "family": fam,
                "config": cname(c),
                "tasks": len(sel),
                "decided": sum(r["status"] != "partial" for r in sel),
                "solved": len(solved),
                "partial": sum(r["status"] == "partial" for r in sel),
                "median_s": statistics.median(r["time_s"] for r in sel),
                "worst_s": max(r["time_s"] for r in sel),
                "median_expanded": statistics.median(r["expanded"] for r in sel),
                "worst_expanded": max(r["expanded"] for r in sel),
                "cost_equal_to_dijkstra": sum(
                    abs(r["cost"] - base[r["task"]]["cost"]) < 1e-9 for r in both),
                "solved_by_both": len(both),
                "cost_ratio_to_dijkstra_max": max(ratios) if ratios else None,
            }
    return summary


COST_TOL = 1e-6  # relative: costs this close are equal


def agreement(rows: list[dict]) -> dict[str, Any] | None:
    """astar + unfold (TARGET) checked against Dijkstra (BASELINE) on every task both ran:
    status and cost. Disagreements: `false_infeasible` (A* says infeasible, Dijkstra solves),
    `costlier` (both solve, A*'s plan costs more), `cheaper` (A* cheaper than Dijkstra: the
    baseline is not optimal, a bug either way), `other` (any other status pair of decided
    runs); a task where either run is partial (a limit reached) is `undecided`, not compared.
    Per family and in all; None when the run lacks one of the two configurations."""
    from vftwin.planner import bench_objects as bo

    tgt = {r["task"]: r for r in rows if r["config"] == cname(TARGET)}
    base = {r["task"]: r for r in rows if r["config"] == cname(BASELINE)}
    both = [t for t in tgt if t in base]
    if not both:
        return None
    kinds = ("false_infeasible", "costlier", "cheaper", "other")
    fams = [f for f in (*bo.FAMILIES, *sorted({tgt[t]["family"] for t in both}))
            if any(tgt[t]["family"] == f for t in both)]
    per = {f: {"tasks": 0, "compared": 0, "agree": 0, "undecided": 0, **dict.fromkeys(kinds, 0)}
           for f in dict.fromkeys([*fams, "all"])}
    listing = []
    for t in both:
        a, d = tgt[t], base[t]
        if "partial" in (a["status"], d["status"]):
            kind = "undecided"
        elif a["status"] == d["status"] == "solved":
            tol = COST_TOL * max(1.0, abs(d["cost"]))
            kind = ("costlier" if a["cost"] > d["cost"] + tol else
                    "cheaper" if a["cost"] < d["cost"] - tol else "agree")
        elif a["status"] == d["status"]:
            kind = "agree"
        elif a["status"] == "infeasible" and d["status"] == "solved":
            kind = "false_infeasible"
        else:
            kind = "other"
        for f in (a["family"], "all"):
            c = per[f]
            c["tasks"] += 1
            c["compared"] += kind != "undecided"
            c[kind] += 1
        if kind in kinds:
            listing.append({"task": t, "family": a["family"], "kind": kind,
                            "astar_status": a["status"], "astar_cost": a["cost"],
                            "dijkstra_status": d["status"], "dijkstra_cost": d["cost"],
                            "astar_message": a.get("message", "")})
    return {"target": cname(TARGET), "baseline": cname(BASELINE), "per_family": per,
            "disagreements": listing}


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:g}"


def print_agreement(ag: dict[str, Any] | None) -> None:
    if ag is None:
        print(f"\nagreement: not checked (needs both {cname(TARGET)} and {cname(BASELINE)})")
        return
    print(f"\n{ag['target']} against {ag['baseline']} (status and cost):")
    print(f"{'family':16s} {'tasks':>6s} {'agree':>6s} {'false inf':>9s} {'costlier':>8s} "
          f"{'cheaper':>7s} {'other':>6s} {'undecided':>9s}")
    for f, c in ag["per_family"].items():
        print(f"{f:16s} {c['tasks']:>6d} {c['agree']:>6d} {c['false_infeasible']:>9d} "
              f"{c['costlier']:>8d} {c['cheaper']:>7d} {c['other']:>6d} {c['undecided']:>9d}")
    for x in ag["disagreements"]:
        print(f"  {x['kind']:16s} {x['task']:28s} astar {x['astar_status']} "
              f"{_num(x['astar_cost'])}, dijkstra {x['dijkstra_status']} "
              f"{_num(x['dijkstra_cost'])}"
              + (f": {x['astar_message'][:160]}" if x["astar_message"] else ""))


def print_random_summary(summary: dict[str, Any]) -> None:
    print(f"\n{'family':16s} {'configuration':28s} {'decided':>9s} {'partial':>7s} "
          f"{'median ms':>9s} {'worst ms':>9s} {'med exp':>8s} {'= dijkstra':>11s} "
          f"{'cost/dijk max':>13s}")
    for v in summary.values():
        cr = v["cost_ratio_to_dijkstra_max"]
        print(f"{v['family']:16s} {v['config']:28s} {v['decided']:>4d}/{v['tasks']:<4d} "
              f"{v['partial']:>7d} {v['median_s'] * 1e3:9.2f} {v['worst_s'] * 1e3:9.2f} "
              f"{v['median_expanded']:8.0f} {v['cost_equal_to_dijkstra']:>5d}/"
              f"{v['solved_by_both']:<5d} {cr if cr is not None else float('nan'):13.3f}")


def random_mode(a: argparse.Namespace, configs: list) -> tuple[dict, list[str], dict]:
    from vftwin.model.hand import load_hand

    hand = load_hand()
    objects = author_random_objects(a, hand)
    rows, tasks, per_planner = plan_random_tasks(objects, configs, hand, a.time_limit,
                                                 a.model)
    summary = summarise_random(rows, configs)
    print_random_summary(summary)
    agree = agreement(rows)
    print_agreement(agree)
    rss = None
    tgt_rows = [r for r in rows if r["config"] == cname(TARGET)]
    if tgt_rows and not a.no_rss:
        worst = max(tgt_rows, key=lambda r: r["time_s"])
        oname, tname = worst["task"].split("/")
        spec = next(s for _, s in objects if s["name"] == oname)
        rss = worst_task_rss(spec, tname, a.time_limit, a.model)
        rss["task"] = worst["task"]
        print(f"worst astar+unfold task {worst['task']}: {worst['time_s'] * 1e3:.1f} ms; alone in "
              f"a fresh process: peak RSS {rss['peak_rss_mb']:.0f} MB "
              f"({rss['before_rss_mb']:.0f} MB before planning)")
    return ({"mode": "random", "n": len(tasks), "seed": a.seed, "objects": len(objects),
             "summary": summary, "agreement": agree, "worst_task_rss": rss, "rows": rows},
            tasks, per_planner)


def worst_task_rss(spec: dict, task: str, time_limit: float, model: str = "physics"
                   ) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "object.json"
        f.write_text(json.dumps(spec))
        out = subprocess.run(
            [sys.executable, __file__, "--rss-of", str(f), task, "--time-limit", str(time_limit),
             "--model", model],
            capture_output=True, text=True, check=True,
            env={**os.environ, disk_cache.ENV_SWITCH: "off"},
        )
    return json.loads(out.stdout)


def rss_of(path: str, task: str, time_limit: float, model: str = "physics") -> int:
    from vftwin.model.hand import load_hand
    from vftwin.model.objects import object_from_spec
    from vftwin.planner.problem import build_problem

    obj = object_from_spec(json.loads(Path(path).read_text()))
    hand = load_hand()
    registry()
    before = _status_mb("VmHWM")
    r = run(lambda: build_problem(obj, obj.tasks[task], hand, model=model), TARGET, time_limit)
    print(json.dumps({"before_rss_mb": before, "peak_rss_mb": _status_mb("VmHWM"), **r}))
    return 0


def _status_mb(field: str) -> float:
    """A /proc/self/status memory figure in MB (VmHWM: this process's peak RSS; unlike
    getrusage's ru_maxrss it does not carry the parent's peak across fork and exec)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    return float("nan")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="paper tasks: plans per task")
    ap.add_argument("--tasks", nargs="*", help="paper tasks: only these")
    ap.add_argument("--random", type=int, metavar="N", help="N random tasks instead")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--objects", type=int, help="random objects (default max(20, N/10))")
    ap.add_argument("--families", nargs="*", metavar="FAMILY",
                    help="random objects: draw these families in turn (default: "
                    "box regular_prism irregular_prism rounded_prism scanned; also "
                    "truncated_triangle)")
    ap.add_argument("--configs", nargs="*", help="strategy+heuristic(w=W) names to run")
    ap.add_argument("--time-limit", type=float, default=10.0, help="seconds per plan")
    ap.add_argument("--no-rss", action="store_true", help="skip the worst task's RSS run")
    ap.add_argument("--json", type=Path, help="also write the JSON here")
    ap.add_argument("--model", default="physics",
                    help="planner model (vftwin/data/models/NAME.json); tools/compare_models.py "
                    "times two models in one run")
    ap.add_argument("--ompl-log", type=Path, help="also write OMPL's benchmark log here")
    ap.add_argument("--rss-of", nargs=2, metavar=("OBJECT_JSON", "TASK"), help=argparse.SUPPRESS)
    ap.add_argument("--cache-dir", type=Path,
                    help="paper tasks: the planner's disk cache folder (default: a new, empty one)")
    ap.add_argument("--no-disk-rerun", action="store_true",
                    help="paper tasks: skip the second process with the disk cache warm")
    ap.add_argument("--disk-child", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    configs = [c for c in CONFIGS if not a.configs or cname(c) in a.configs]
    if not configs:
        ap.error(f"--configs: none of {a.configs} is one of {[cname(c) for c in CONFIGS]}")
    if a.random is not None and a.random < 1:
        ap.error("--random N needs N >= 1")
    from vftwin.planner import bench_objects as bo

    unknown = [f for f in a.families or () if f not in (*bo.FAMILIES, *bo.EXTRA_FAMILIES)]
    if unknown:
        ap.error(f"--families: unknown {unknown}; known: {[*bo.FAMILIES, *bo.EXTRA_FAMILIES]}")
    # random objects are authored for this run only: nothing for the disk cache to keep
    disk_cache.switch_off(bool(a.random or a.rss_of))
    try:
        return _main(a, configs)
    finally:
        disk_cache.switch_off(False)


def _main(a: argparse.Namespace, configs: list) -> int:
    if a.rss_of:
        return rss_of(a.rss_of[0], a.rss_of[1], a.time_limit, a.model)
    registry()  # imports and plugin discovery: process start-up, never timed
    t0 = time.perf_counter()
    out, tasks, per_planner = random_mode(a, configs) if a.random else paper_mode(a, configs)
    total = time.perf_counter() - t0
    out["total_s"] = total
    if a.ompl_log:
        from importlib.metadata import PackageNotFoundError, version

        from vftwin.planner.ompl_log import log_text
        from vftwin.storage import atomic_write_text

        try:
            vft_version = version("vftwin")
        except PackageNotFoundError:
            vft_version = "unknown"
        text = log_text(
            f"vftwin_{out['mode']}_tasks", tasks,
            {f"vftwin_{k.replace('(', '_').replace(')', '').replace('=', '')}": v
             for k, v in per_planner.items()},
            seed=a.seed, time_limit=a.time_limit, total_time=total, version=vft_version,
            properties={"tasks": len(tasks)},
        )
        atomic_write_text(a.ompl_log, text)
        log(f"OMPL benchmark log written to {a.ompl_log}")
    text = json.dumps(out, indent=1)
    if a.json:
        a.json.write_text(text + "\n")
        print(f"JSON written to {a.json}")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
