"""Real-time factor of the twin: simulated seconds per wall second for a full plan.

    python tools/bench_twin.py [--task square_prism/1] [--plan PLAN.json] [--arm panda]
                               [--repeats 5] [--json]

Plans the task with the planner (or reads --plan), runs it `repeats` times on one core at
240 Hz, and reports the median RTF (wall clock, trial set-up included) and the median
simulated seconds per CPU second of the process (less sensitive to other load on the machine).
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

from vftwin.twin.trial import run_trial  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="square_prism/1")
    ap.add_argument("--plan", type=Path)
    ap.add_argument("--arm", default="panda", choices=["panda", "floating"])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    if a.plan:
        plan = json.loads(a.plan.read_text())
    else:
        from vftwin.planner.api import plan as make_plan

        plan = make_plan(a.task, time_limit=120)
    rtf, walls, cpu_rtf = [], [], []
    for _ in range(a.repeats):
        c0 = time.process_time()
        res = run_trial(plan, arm=a.arm)
        cpu = time.process_time() - c0
        rtf.append(res["sim_time_s"] / res["wall_time_s"])
        cpu_rtf.append(res["sim_time_s"] / max(cpu, 1e-9))
        walls.append(res["wall_time_s"])
    out = {
        "task": plan.get("task"), "arm": a.arm, "hz": 240, "steps": len(plan["steps"]),
        "sim_time_s": res["sim_time_s"], "repeats": a.repeats,
        "wall_time_s": [round(w, 3) for w in walls],
        "rtf_median": round(statistics.median(rtf), 2),
        "rtf_min": round(min(rtf), 2), "rtf_max": round(max(rtf), 2),
        # simulated seconds per CPU second of this process: what one unshared core gives
        "cpu_rtf_median": round(statistics.median(cpu_rtf), 2),
        "load_average": [round(x, 2) for x in os.getloadavg()],
        "cpu_count": os.cpu_count(),
    }
    if a.json:
        print(json.dumps(out))
    else:
        print(f"{out['task']} on {a.arm} at 240 Hz: {out['steps']} steps, "
              f"{out['sim_time_s']:.1f} s simulated; RTF median {out['rtf_median']}x "
              f"(min {out['rtf_min']}, max {out['rtf_max']}) over {a.repeats} runs, "
              f"per CPU second {out['cpu_rtf_median']}x; "
              f"load average {out['load_average']} on {out['cpu_count']} CPUs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
