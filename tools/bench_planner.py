"""Planner benchmark: every catalog task with every strategy; a table and JSON.

    python tools/bench_planner.py [--repeats 5] [--tasks T ...] [--json out.json]

`time_s` is what the planner reports for a task: problem construction, heuristic
preparation and search, everything but the Python start-up. Each configuration runs
`--repeats` times in a fresh problem (no caches survive between runs) and the median is kept.
Times are quoted as ratios against the baseline measured in the same run (Dijkstra, an
uninformed search over the same model) because this machine is shared and noisy; the
authors' planner times (paper_tasks.json, measured on this kind of machine) are shown beside.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("VFTWIN_PLUGINS", "none")

from vftwin.model.catalog import Catalog  # noqa: E402
from vftwin.planner.api import make_problem, solve  # noqa: E402

CONFIGS = [
    ("astar", "unfold", 1.0),
    ("dijkstra", "zero", 1.0),
    ("weighted-astar", "unfold", 2.0),
    ("greedy", "unfold", 1.0),
    ("weighted-astar", "paper", 100.0),  # what the authors' code ran
]
BASELINE = ("dijkstra", "zero", 1.0)


def run_one(tid: str, strategy: str, heuristic: str, weight: float) -> dict:
    t0 = time.perf_counter()
    problem = make_problem(tid)
    r = solve(
        problem, strategy=strategy, heuristic=heuristic, weight=weight, started=t0, time_limit=60.0
    )
    return {
        "status": r.status,
        "cost": r.cost,
        "expanded": r.stats["expanded"],
        "time_s": r.stats["time_s"],
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--tasks", nargs="*")
    ap.add_argument("--json", type=Path, help="also write the JSON here")
    a = ap.parse_args(argv)
    cat = Catalog()
    tasks = a.tasks or cat.task_ids()
    rows = []
    for tid in tasks:
        ref = cat.task(tid)[1].reference or {}
        for strat, heur, w in CONFIGS:
            runs = [run_one(tid, strat, heur, w) for _ in range(a.repeats)]
            times = [r["time_s"] for r in runs]
            rows.append(
                {
                    "task": tid,
                    "strategy": strat,
                    "heuristic": heur,
                    "weight": w,
                    "status": runs[0]["status"],
                    "cost": runs[0]["cost"],
                    "expanded": runs[0]["expanded"],
                    "median_s": statistics.median(times),
                    "max_s": max(times),
                    "reference_cost": ref.get("cost"),
                    "reference_time_s": ref.get("plan_time_s"),
                }
            )
            print(
                f"{tid:28s} {strat:15s} {heur:7s} w={w:<5g} {runs[0]['status']:10s} "
                f"cost={runs[0]['cost']:<6g} exp={runs[0]['expanded']:<7d} "
                f"median={statistics.median(times) * 1e3:8.1f} ms",
                file=sys.stderr,
                flush=True,
            )
    summary = {}
    for strat, heur, w in CONFIGS:
        sel = [r for r in rows if (r["strategy"], r["heuristic"], r["weight"]) == (strat, heur, w)]
        base = {
            r["task"]: r for r in rows if (r["strategy"], r["heuristic"], r["weight"]) == BASELINE
        }
        ratios = [r["median_s"] / base[r["task"]]["median_s"] for r in sel]
        summary[f"{strat}+{heur}(w={w:g})"] = {
            "median_task_s": statistics.median(r["median_s"] for r in sel),
            "worst_task_s": max(r["median_s"] for r in sel),
            "median_ratio_to_dijkstra": statistics.median(ratios),
            "solved": sum(r["status"] == "solved" for r in sel),
            "tasks": len(sel),
        }
    ref_times = [
        r["reference_time_s"]
        for r in rows
        if r["strategy"] == "astar" and r["reference_time_s"] is not None
    ]
    au = [r for r in rows if r["strategy"] == "astar" and r["reference_time_s"] is not None]
    speedups = [r["reference_time_s"] / r["median_s"] for r in au]
    out = {
        "repeats": a.repeats,
        "summary": summary,
        "authors_planner": {
            "median_s": statistics.median(ref_times) if ref_times else None,
            "median_speedup_of_astar_unfold": statistics.median(speedups) if speedups else None,
        },
        "rows": rows,
    }
    print(
        f"\n{'configuration':36s} {'solved':>7s} {'median ms':>10s} {'worst ms':>10s} "
        f"{'x dijkstra':>11s}"
    )
    for k, v in summary.items():
        print(
            f"{k:36s} {v['solved']:>3d}/{v['tasks']:<3d} {v['median_task_s'] * 1e3:10.1f} "
            f"{v['worst_task_s'] * 1e3:10.1f} {v['median_ratio_to_dijkstra']:11.3f}"
        )
    if speedups:
        print(
            f"authors' planner: median {out['authors_planner']['median_s']:.2f} s per task; "
            f"astar+unfold is {statistics.median(speedups):.0f}x faster (median over tasks)"
        )
    text = json.dumps(out, indent=1)
    if a.json:
        a.json.write_text(text + "\n")
    print(text if not a.json else f"JSON written to {a.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
