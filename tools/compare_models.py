"""The paper's tasks under two planner models, side by side, in one run: status, cost and
actions of each task's plan per model, and planning times (astar + unfold), interleaved per
task so both models see the same machine load.

    python tools/compare_models.py [--models reference physics] [--repeats 3]
        [--tasks T ...] [--time-limit 60] [--json out.json]

Times are each task's median over the repeats (the first plan, caches cold for that model,
included); the summary gives per model the median and worst task and their ratio to the
first model's, measured in this run. Exit 2 on bad input.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("VFTWIN_PLUGINS", "none")
os.environ.setdefault("VFTWIN_CACHE", "off")  # no disk cache: every first plan is cold

from vftwin.errors import VftwinError  # noqa: E402


def plan_once(task: str, model: str, time_limit: float) -> dict[str, Any]:
    from vftwin.planner.api import plan

    doc = plan(task, model=model, time_limit=time_limit)
    return {"status": doc.status, "cost": doc.totals.cost if doc.totals else None,
            "actions": [s.primitive for s in doc.steps],
            "time_s": doc.stats["time_s"], "message": doc.message}


def compare(tasks: list[str], models: list[str], repeats: int, time_limit: float
            ) -> dict[str, Any]:
    rows = []
    for t in tasks:
        row: dict[str, Any] = {"task": t}
        times: dict[str, list[float]] = {m: [] for m in models}
        for _ in range(repeats):
            for m in models:
                r = plan_once(t, m, time_limit)
                times[m].append(r["time_s"])
                row[m] = r
        for m in models:
            row[m]["median_s"] = statistics.median(times[m])
        rows.append(row)
        print(f"{t:30s} " + "  ".join(
            f"{m}: {row[m]['status']:10s} cost {row[m]['cost']:6g} "
            f"{row[m]['median_s'] * 1e3:8.1f} ms" for m in models), file=sys.stderr, flush=True)
    summary = {}
    for m in models:
        ts = [r[m]["median_s"] for r in rows]
        summary[m] = {"solved": sum(r[m]["status"] == "solved" for r in rows),
                      "infeasible": sum(r[m]["status"] == "infeasible" for r in rows),
                      "median_s": statistics.median(ts), "worst_s": max(ts)}
    base = summary[models[0]]
    for m in models:
        summary[m]["median_ratio"] = summary[m]["median_s"] / base["median_s"]
        summary[m]["worst_ratio"] = summary[m]["worst_s"] / base["worst_s"]
    changed = [r["task"] for r in rows
               if any((r[m]["status"], r[m]["cost"]) != (r[models[0]]["status"],
                                                        r[models[0]]["cost"]) for m in models)]
    return {"models": models, "repeats": repeats, "rows": rows, "summary": summary,
            "changed": changed}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", nargs="+", default=["reference", "physics"])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--tasks", nargs="*")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    try:
        from vftwin.model.catalog import Catalog
        from vftwin.model.rules import load_model
        from vftwin.plugins import registry

        if a.repeats < 1:
            print("compare_models: --repeats must be >= 1", file=sys.stderr)
            return 2
        for m in a.models:
            load_model(m)
        registry()
        out = compare(a.tasks or Catalog().task_ids(), a.models, a.repeats, a.time_limit)
    except VftwinError as e:
        print(f"compare_models: {e}", file=sys.stderr)
        return e.exit_code
    for m, s in out["summary"].items():
        print(f"{m:10s} solved {s['solved']:2d} infeasible {s['infeasible']:2d}  median "
              f"{s['median_s'] * 1e3:8.1f} ms ({s['median_ratio']:.2f}x)  worst "
              f"{s['worst_s'] * 1e3:8.1f} ms ({s['worst_ratio']:.2f}x)")
    print("changed: " + (", ".join(out["changed"]) or "none"))
    if a.json:
        from vftwin.storage import atomic_write_json

        atomic_write_json(a.json, out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
