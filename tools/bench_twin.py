"""Real-time factor of the twin: simulated seconds per wall second for a full plan.

    python tools/bench_twin.py [--task square_prism/1] [--plan PLAN.json]
                               [--arms panda,panda-dynamic,floating] [--repeats 5] [--json]

Plans the task with the planner (or reads --plan) and runs it `repeats` times per arm on one
core at 240 Hz, the arms interleaved (round-robin, the order rotated each round) so that every
arm sees the same machine. Reports per arm the median real-time factor (wall clock, trial
set-up included) and the median over rounds of its ratio to the first arm's in the same round:
the ratio is the number to compare across machines and loads, the shared machine's absolute
speed varies by up to 2x from minute to minute.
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

from vftwin.twin.arms import arm_names  # noqa: E402
from vftwin.twin.trial import run_trial  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="square_prism/1")
    ap.add_argument("--plan", type=Path)
    ap.add_argument("--arms", default="panda,panda-dynamic,floating",
                    help="comma-separated; ratios are against the first")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    arms = [x.strip() for x in a.arms.split(",") if x.strip()]
    bad = [x for x in arms if x not in arm_names()]
    if bad or not arms:
        ap.error(f"--arms: each of {', '.join(arm_names())}")
    if a.plan:
        from vftwin.twin.plan_check import check_plan

        plan = check_plan(json.loads(a.plan.read_text()), str(a.plan))
    else:
        from vftwin.planner.api import plan as make_plan

        plan = make_plan(a.task, time_limit=120)
    rtf: dict[str, list[float]] = {x: [] for x in arms}
    cpu_rtf: dict[str, list[float]] = {x: [] for x in arms}
    sim_time = 0.0
    for r in range(a.repeats):
        order = arms[r % len(arms):] + arms[:r % len(arms)]
        for arm in order:
            c0 = time.process_time()
            res = run_trial(plan, arm=arm)
            cpu = time.process_time() - c0
            rtf[arm].append(res["sim_time_s"] / res["wall_time_s"])
            cpu_rtf[arm].append(res["sim_time_s"] / max(cpu, 1e-9))
            sim_time = res["sim_time_s"]
    base = arms[0]
    out = {
        "task": plan.task, "hz": 240, "steps": len(plan.steps),
        "sim_time_s": sim_time, "repeats": a.repeats, "baseline": base,
        "load_average": [round(x, 2) for x in os.getloadavg()], "cpu_count": os.cpu_count(),
        "arms": {
            arm: {
                "rtf_median": round(statistics.median(rtf[arm]), 2),
                "rtf_min": round(min(rtf[arm]), 2), "rtf_max": round(max(rtf[arm]), 2),
                # simulated seconds per CPU second of this process
                "cpu_rtf_median": round(statistics.median(cpu_rtf[arm]), 2),
                f"ratio_to_{base}_median": round(statistics.median(
                    x / b for x, b in zip(rtf[arm], rtf[base], strict=True)), 3),
            }
            for arm in arms
        },
    }
    if a.json:
        print(json.dumps(out))
        return 0
    print(f"{out['task']} at 240 Hz: {out['steps']} steps, {sim_time:.1f} s simulated, "
          f"{a.repeats} rounds; load average {out['load_average']} on {out['cpu_count']} CPUs")
    for arm, v in out["arms"].items():
        print(f"  {arm:14s} RTF median {v['rtf_median']:6.2f}x (min {v['rtf_min']}, "
              f"max {v['rtf_max']}), per CPU second {v['cpu_rtf_median']}x, "
              f"{v[f'ratio_to_{base}_median']:.3f} x {base}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
