"""Fresh-process planning beside the authors' planner: one `vftwin plan` process per task.

    python tools/bench_fresh_plan.py [--tasks T ...] [--repeats 5] [--json out.json]
                                     [--baseline /path/to/another/checkout]

What a user sees who plans one task from the command line with the planner's disk cache warm
(vftwin/planner/disk_cache.py): a new process per plan, which reads the parsed object, the
grasp space's record and only the table entries its search touches. The folder is warmed
first (one `vftwin plan` per task, not timed), then every task is planned `--repeats` times,
each in a new process; each plan's `stats.time_s` (everything done for the task that was not
reused, the disk reads included, never the Python start-up) is set beside the authors'
in-process planning time (paper_tasks.json). The task's time is the median of its repeats;
the table gives each task's ratio and the median and the minimum over the tasks. Default
tasks: every paper task with an authors' time.

The machine is shared and noisy: ratios, medians, and the same run's in-process warm plan
(the search with everything in memory) as the floor a disk read cannot beat. `--baseline DIR`
also plans every task with the code of another checkout (PYTHONPATH=DIR, its own cache
folder, warmed the same way), its processes alternating with this one's, so both see the
same load: the table then gives its fresh time beside this one's and the ratio.

Nothing is moved out of `time_s` into process start-up but the imports (the plugins'
discovery and the modules, the default planner model's file): a plan's reads of the disk
cache, its decoding and its search are all inside it.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from bench_planner import authors_times, ratio_stats  # noqa: E402


def plan_process(task: str, env: dict[str, str], out: Path) -> dict[str, Any]:
    """One `vftwin plan` in a new process (the code of the checkout env's PYTHONPATH names,
    run from there); its plan file's stats."""
    cmd = [sys.executable, "-m", "vftwin.cli.main", "plan", task, "-o", str(out)]
    cwd = env.get("PYTHONPATH", str(ROOT)).split(os.pathsep)[0] or str(ROOT)
    r = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    if r.returncode not in (0, 3):  # 3: infeasible, said with its reason (a plan file too)
        raise SystemExit(f"{task}: vftwin plan exited {r.returncode}: {r.stderr.strip()}")
    doc = json.loads(out.read_text())
    return {**doc["stats"], "status": doc.get("status", "solved" if r.returncode == 0
                                               else "infeasible")}


def in_process_warm(tasks: list[str], env: dict[str, str]) -> dict[str, float]:
    """Each task's second plan in one process (everything in memory): the floor."""
    code = (
        "import json, sys\n"
        "from vftwin.planner.api import plan\n"
        "out = {}\n"
        "for t in sys.argv[1:]:\n"
        "    plan(t)\n"
        "    # a PlanFile record (a checkout older than issue 30: a dict)\n"
        "    stats = lambda p: p['stats'] if isinstance(p, dict) else p.stats\n"
        "    out[t] = min(stats(plan(t))['time_s'] for _ in range(3))\n"
        "print(json.dumps(out))\n"
    )
    r = subprocess.run([sys.executable, "-c", code, *tasks], env=env, cwd=ROOT,
                       capture_output=True, text=True, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="*", help="paper tasks (default: every one the authors "
                    "timed)")
    ap.add_argument("--repeats", type=int, default=5, help="fresh processes per task")
    ap.add_argument("--json", type=Path, help="also write the results here")
    ap.add_argument("--baseline", type=Path, help="another checkout, planned alternately "
                    "with this one (e.g. /work/main): before/after on the same load")
    a = ap.parse_args(argv)
    authors, source = authors_times()
    if not authors:
        raise SystemExit("no authors' times found (paper_tasks.json)")
    tasks = a.tasks or sorted(authors)
    missing = [t for t in tasks if t not in authors]
    if missing:
        raise SystemExit(f"no authors' time for {missing}")
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "VFTWIN_CACHE_DIR": str(Path(tmp) / "cache"),
               "VFTWIN_PLUGINS": "none", "PYTHONPATH": str(ROOT)}
        base_env = None
        if a.baseline is not None:
            base_env = {**env, "VFTWIN_CACHE_DIR": str(Path(tmp) / "baseline-cache"),
                        "PYTHONPATH": str(a.baseline.resolve())}
        out = Path(tmp) / "plan.json"
        for t in tasks:  # warm the folder (not timed)
            plan_process(t, env, out)
            if base_env is not None:
                plan_process(t, base_env, out)
        rows = []
        for t in tasks:
            runs, base = [], []
            for _ in range(a.repeats):
                runs.append(plan_process(t, env, out))
                if base_env is not None:
                    base.append(plan_process(t, base_env, out)["time_s"])
            times = [r["time_s"] for r in runs]
            rows.append({
                "task": t, "authors_s": authors[t], "fresh_s": statistics.median(times),
                "fresh_all_s": times, "reused": runs[-1].get("reused", []),
                "expanded": runs[-1].get("expanded"), "status": runs[-1]["status"],
            })
            if base:
                rows[-1].update(baseline_fresh_s=statistics.median(base), baseline_all_s=base)
        floor = in_process_warm(tasks, env)
    for r in rows:
        r["speedup"] = r["authors_s"] / r["fresh_s"]
        r["warm_in_process_s"] = floor[r["task"]]
        r["disk_overhead"] = r["fresh_s"] / floor[r["task"]]
        if "baseline_fresh_s" in r:
            r["baseline_speedup"] = r["authors_s"] / r["baseline_fresh_s"]
            r["baseline_over_fresh"] = r["baseline_fresh_s"] / r["fresh_s"]
    summary = {
        "command": "python tools/bench_fresh_plan.py " + " ".join(argv or sys.argv[1:]),
        "authors_times": source, "repeats": a.repeats,
        "speedup": ratio_stats([r["speedup"] for r in rows]),
        "fresh_over_warm": ratio_stats([r["disk_overhead"] for r in rows]),
        "rows": rows,
    }
    based = a.baseline is not None
    if based:
        summary["baseline"] = str(a.baseline)
        summary["baseline_speedup"] = ratio_stats([r["baseline_speedup"] for r in rows])
        summary["baseline_over_fresh"] = ratio_stats([r["baseline_over_fresh"] for r in rows])
    extra = f" {'base ms':>9s} {'base/this':>9s}" if based else ""
    print(f"{'task':32s} {'authors s':>9s} {'fresh ms':>9s} {'warm ms':>8s} {'speed-up':>9s}"
          + extra)
    for r in rows:
        extra = (f" {r['baseline_fresh_s'] * 1e3:9.2f} {r['baseline_over_fresh']:8.2f}x"
                 if based else "")
        print(f"{r['task']:32s} {r['authors_s']:9.2f} {r['fresh_s'] * 1e3:9.2f} "
              f"{r['warm_in_process_s'] * 1e3:8.2f} {r['speedup']:8.0f}x" + extra)
    s = summary["speedup"]
    print(f"speed-up over the authors, a fresh process per plan: median {s['median']:.0f}x, "
          f"min {s['min']:.0f}x over {len(rows)} tasks ({a.repeats} processes each)")
    if based:
        b, q = summary["baseline_speedup"], summary["baseline_over_fresh"]
        print(f"baseline {a.baseline}, the same load: median {b['median']:.0f}x, min "
              f"{b['min']:.0f}x; baseline time / this time: median {q['median']:.2f}x, "
              f"min {q['min']:.2f}x")
    if a.json:
        a.json.write_text(json.dumps(summary, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
