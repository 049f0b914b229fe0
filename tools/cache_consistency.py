"""Plans with a shared, concurrently written disk cache against plans made with none.

    python tools/cache_consistency.py [--tasks T ...] [--rounds 3] [--writers 2] [--seed 0]
                                      [--models physics reference] [--json out.json]
                                      [--cache DIR [--rounds 0]]

The planner's disk cache (vftwin/planner/disk_cache.py) is written by every process that
plans: a campaign's workers write one object's file at the same time, each with its own
numbering of the grasps it found. A cache is correct only if what it serves never changes
a plan. This tool plans every task with the cache off (the reference), then lets `--writers`
processes at a time fill one cache folder, each planning every task in its own shuffled order
with every model of `--models`, `--rounds` times; then it plans every task again from that
folder, each plan with the process's memory emptied first (as a new process would), and
compares status, cost, the primitives and the search's expansions with the reference.
`--cache DIR --rounds 0` checks a folder something else filled (a campaign's workers).
Exit 1 when any differs, with the task and what differs.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def signature(plan: Any) -> dict[str, Any]:
    """What must not depend on the cache: the answer and the search that found it."""
    doc = plan.to_json()  # a PlanFile record, as the plan file holds it
    return {"status": doc["status"], "cost": (doc.get("totals") or {}).get("cost"),
            "steps": [s["primitive"] for s in doc.get("steps", [])],
            "expanded": doc["stats"]["expanded"]}


def plan_all(tasks: list[str], models: list[str], fresh_each: bool) -> dict[str, Any]:
    """Every (task, model) planned in this process; `fresh_each`: memory emptied before each."""
    from vftwin.errors import VftwinError
    from vftwin.planner import reuse
    from vftwin.planner.api import plan

    out: dict[str, Any] = {}
    for t in tasks:
        for m in models:
            if fresh_each:
                reuse.clear()
            try:
                out[f"{t}@{m}"] = signature(plan(t, model=m, time_limit=120))
            except VftwinError as e:
                out[f"{t}@{m}"] = {"error": str(e).splitlines()[0]}
    reuse.flush()
    return out


def run_worker(args: argparse.Namespace) -> None:
    tasks = list(args.tasks)
    random.Random(args.seed).shuffle(tasks)
    print(json.dumps(plan_all(tasks, args.models, fresh_each=args.fresh_each)))


def subprocess_plan(tasks: list[str], models: list[str], seed: int, cache: Path | None,
                    fresh_each: bool = False) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "VFTWIN_PLUGINS": "none"}
    if cache is None:
        env["VFTWIN_CACHE"] = "off"
    else:
        env["VFTWIN_CACHE_DIR"] = str(cache)
    cmd = [sys.executable, __file__, "--worker", "--seed", str(seed), "--tasks", *tasks,
           "--models", *models] + (["--fresh-each"] if fresh_each else [])
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, text=True)


def result(p: subprocess.Popen) -> dict[str, Any]:
    out, _ = p.communicate()
    if p.returncode != 0:
        raise SystemExit(f"a planning process exited {p.returncode}")
    return json.loads(out.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", nargs="*", default=None, help="default: every catalog task")
    ap.add_argument("--models", nargs="*", default=["physics"])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--writers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--cache", type=Path, default=None,
                    help="a cache folder to fill and check (default: a new temporary one); "
                         "with --rounds 0, one other tools filled (a campaign's)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--fresh-each", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        run_worker(args)
        return 0
    if args.tasks is None:
        os.environ["VFTWIN_PLUGINS"] = "none"
        from vftwin.model.catalog import Catalog

        cat = Catalog()
        args.tasks = [f"{o}/{t}" for o in cat.names() for t in cat.load(o).tasks]
    reference = result(subprocess_plan(args.tasks, args.models, 0, None))
    print(f"reference: {len(reference)} plans with the cache off", file=sys.stderr)
    with tempfile.TemporaryDirectory(prefix="vftwin-cache-consistency-") as tmp:
        cache = args.cache or Path(tmp) / "cache"
        for r in range(args.rounds):
            # odd writers empty their memory before each plan, so they write after each
            procs = [subprocess_plan(args.tasks, args.models, args.seed + 100 * r + w, cache,
                                     fresh_each=w % 2 == 1) for w in range(args.writers)]
            for p in procs:
                result(p)
            print(f"round {r + 1}: {args.writers} writers done", file=sys.stderr)
        served = result(subprocess_plan(args.tasks, args.models, 0, cache, fresh_each=True))
    bad = {k: (reference[k], served.get(k)) for k in reference if served.get(k) != reference[k]}
    for k, (a, b) in bad.items():
        print(f"{k}: no cache {a} / shared cache {b}")
    print(f"{len(reference) - len(bad)}/{len(reference)} plans identical with the shared cache")
    if args.json:
        args.json.write_text(json.dumps({"reference": reference, "served": served,
                                         "differ": sorted(bad)}, indent=1))
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
