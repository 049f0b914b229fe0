"""How reproducible is each task's nominal twin outcome? Every task runs nominally and with five
start grasps moved by 10 um (a tenth of the Panda's repeatability); a plan whose outcome flips
between them has no reproducible nominal outcome, and only tasks that agree in all six are
worth pinning as tests.

    python tools/twin_robustness.py [TASK|OBJECT ...] [--arm panda] [--model physics]
        [--workers 2] [--json]

Prints one line per task: P = no drop and final overlap within 10 points of the prediction,
D = dropped, . = kept but off; then the totals and the aggregate real-time factor.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.twin.arms import arm_names  # noqa: E402

OFFSETS = ((0.0, 0.0, 0.0), (1e-5, 0.0, 0.0), (-1e-5, 0.0, 0.0), (0.0, 1e-5, 0.0),
           (0.0, -1e-5, 0.0), (0.0, 0.0, 1e-5))


def _plan(job: tuple[str, str]) -> Any:
    from vftwin.planner.api import plan

    task, model = job
    return plan(task, time_limit=120, model=model)


def _trial(job: tuple[Any, str, int]) -> tuple[str, int, str, float, float]:
    from vftwin.twin.trial import run_trial

    plan, arm, k = job
    r = run_trial(plan, arm=arm, params={"grasp_offset": list(OFFSETS[k])})
    pred = r["final"]["predicted_overlap"]
    ok = not r["dropped"] and all(abs(r["final"]["overlap"][s] - pred[s]) <= 0.10
                                  for s in ("left", "right"))
    mark = "P" if ok else ("D" if r["dropped"] else ".")
    return str(plan.task), k, mark, r["sim_time_s"], r["wall_time_s"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("targets", nargs="*", help="task ids or object names; default: every task")
    ap.add_argument("--arm", default="panda", choices=arm_names())
    ap.add_argument("--model", default=None,
                    help="planner model (vftwin/data/models/); default: the planner's default")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    from vftwin.errors import VftwinError
    from vftwin.model.rules import DEFAULT_MODEL, load_model

    try:
        model = load_model(a.model or DEFAULT_MODEL).name  # an unknown name fails at once
    except VftwinError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    from vftwin.cli.app import catalog
    from vftwin.cli.campaign_cmds import resolve_targets

    tasks = resolve_targets(a.targets, None) or catalog(None).task_ids()
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as pool:
        plans = [p for p in pool.map(_plan, [(t, model) for t in tasks])
                 if p.status == "solved"]
        jobs = [(p, a.arm, k) for p in plans for k in range(len(OFFSETS))]
        rows = list(pool.map(_trial, jobs))
    marks: dict[str, list[str]] = {}
    for task, _k, mark, _s, _w in sorted(rows):
        marks.setdefault(task, []).append(mark)
    sim = sum(r[3] for r in rows)
    wall = sum(r[4] for r in rows)
    out = {
        "arm": a.arm, "model": model, "offsets_m": [list(o) for o in OFFSETS],
        "tasks": {t: "".join(m) for t, m in marks.items()},
        "reproducible_pass": sorted(t for t, m in marks.items() if set(m) == {"P"}),
        "reproducible_fail": sorted(t for t, m in marks.items() if "P" not in m),
        "trials": len(rows), "passed": sum(r[2] == "P" for r in rows),
        "rtf_aggregate": round(sim / wall, 2), "elapsed_s": round(time.perf_counter() - t0, 1),
    }
    if a.json:
        print(json.dumps(out))
        return 0
    for t, m in out["tasks"].items():
        print(f"{t:30s} {m}")
    print(f"{a.arm}, model {model}: {out['passed']}/{out['trials']} trials pass; all 6 pass: "
          f"{len(out['reproducible_pass'])} tasks, none pass: {len(out['reproducible_fail'])}, "
          f"mixed: {len(marks) - len(out['reproducible_pass']) - len(out['reproducible_fail'])}"
          f"; {out['elapsed_s']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
