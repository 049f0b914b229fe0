"""Campaign throughput (trials per minute) with 1 and 2 workers, and their ratio.

    .venv/bin/python tools/bench_campaign.py [--tasks T ...] [--trials N] [--noise P] [--json]

Plans are made once, before timing, and copied into each campaign folder, so the numbers are
the trial throughput of a campaign (worker start-up, the twin, recording) without planning.
The machine's load average is reported with each run: other work on the cores lowers the
2-worker figure.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.campaign import CampaignConfig, load_profile, run_campaign  # noqa: E402
from vftwin.campaign.store import CampaignStore  # noqa: E402

DEFAULT_TASKS = ["hexagonal_prism_short/3", "hexagonal_prism_tall/2", "rectangular_prism_small/4"]


def bench(tasks: list[str], trials: int, noise: str, workers: int, plans: dict) -> dict[str, Any]:
    with tempfile.TemporaryDirectory(prefix="bench_campaign_") as d:
        out = Path(d) / "c"
        store = CampaignStore(out)
        for t, p in plans.items():
            store.save_plan(t, p)
        load0 = os.getloadavg()[0]
        cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        stamps: list[float] = []
        cfg = CampaignConfig(
            out=out, tasks=tasks, trials=trials, noise=load_profile(noise), workers=workers
        )
        t0 = time.perf_counter()
        s = run_campaign(cfg, on_progress=lambda p: stamps.append(time.perf_counter()))
        wall = time.perf_counter() - t0
        trial_phase = stamps[-1] - stamps[0]  # first dispatch .. last record (no report)
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)  # workers are joined by now
    cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    n = s["ran_trials"]
    return {
        "workers": workers,
        "trials": n,
        "errors": s["all"]["errors"],
        "wall_s": round(wall, 2),
        "trials_per_min": round(60.0 * n / wall, 2),
        "trial_phase_s": round(trial_phase, 2),
        "trials_per_min_trial_phase": round(60.0 * n / trial_phase, 2),
        "mean_trial_wall_s": round(s["all"]["wall_time_per_trial_s"], 3),
        "worker_cpu_s_per_trial": round(cpu / n, 3),
        "cores_busy": round(cpu / wall, 2),  # ~workers on an otherwise idle machine
        "load_before": round(load0, 2),
        "load_after": round(os.getloadavg()[0], 2),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tasks", nargs="+", default=DEFAULT_TASKS)
    ap.add_argument("--trials", type=int, default=15, help="trials per task")
    ap.add_argument("--noise", default="default")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)

    from vftwin.planner.api import plan

    plans = {t: plan(t, time_limit=120).to_json() for t in a.tasks}  # as the store holds them
    runs = [bench(a.tasks, a.trials, a.noise, w, plans) for w in (1, 2)]
    ratio = runs[1]["trials_per_min"] / runs[0]["trials_per_min"]
    key = "trials_per_min_trial_phase"
    ratio_trials = runs[1][key] / runs[0][key]
    result = {"tasks": a.tasks, "noise": a.noise, "cpus": os.cpu_count(), "runs": runs,
              "speedup_2_over_1": round(ratio, 3),
              "speedup_2_over_1_trial_phase": round(ratio_trials, 3)}  # fmt: skip
    if a.json:
        print(json.dumps(result, indent=1))
    else:
        for r in runs:
            print(
                f"{r['workers']} worker(s): {r['trials']} trials in {r['wall_s']:.1f} s = "
                f"{r['trials_per_min']:.1f} trials/min ({r['trials_per_min_trial_phase']:.1f} "
                f"over the trial phase; load {r['load_before']} -> "
                f"{r['load_after']}; workers kept {r['cores_busy']} cores busy; "
                f"{r['worker_cpu_s_per_trial']} CPU s/trial; {r['errors']} errors)"
            )
        print(f"2 workers / 1 worker: {ratio:.2f}x end to end, {ratio_trials:.2f}x over the "
              "trial phase (without settings, plots and report)")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
