"""How reproducible is each task's nominal twin outcome? Every task runs nominally and with five
start grasps moved by 10 um (a tenth of the Panda's repeatability); a plan whose outcome flips
between them has no reproducible nominal outcome, and only tasks that agree in all six are
worth pinning as tests.

    python tools/twin_robustness.py [TASK|OBJECT ...] [--arm panda] [--model physics]
        [--workers 2] [--json] [--catalog DIR] [--gate] [--params NAME=VALUE ...]

Prints one line per task: P = no drop and final overlap within 10 points of the prediction,
D = dropped, . = kept but off; then the totals and the aggregate real-time factor.
`--gate`: the nominal run only, judged as `vftwin simulate --gate` judges it (no drop, every
step run, each finger's final overlap at most 0.1 below the prediction): e.g. every solved
task of the random objects `tools/feasibility_atlas.py --random N --write DIR` wrote
(`--catalog DIR r000_box r001_regular_prism ...`, or `--catalog DIR` alone for all of them).
`--params`: twin parameters for every run, as `tools/feasibility_atlas.py --params` takes them
(e.g. `roll_flat_tol_deg=0.5`, docs/slide_twin.md); the start offsets are added to them.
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


def _trial(job: tuple[Any, str, int, bool, dict[str, Any]]) -> tuple[str, int, str, float, float]:
    from vftwin.campaign.gate import trial_gate
    from vftwin.twin.trial import run_trial

    plan, arm, k, gate, params = job
    r = run_trial(plan, arm=arm, params={**params, "grasp_offset": list(OFFSETS[k])})
    pred = r["final"]["predicted_overlap"]
    ok = (trial_gate(r)["passed"] if gate else
          not r["dropped"] and all(abs(r["final"]["overlap"][s] - pred[s]) <= 0.10
                                   for s in ("left", "right")))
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
    ap.add_argument("--catalog", action="append", default=[], type=Path, metavar="DIR",
                    help="extra catalog folder (repeatable); no target: its tasks only")
    ap.add_argument("--gate", action="store_true",
                    help="the nominal run only, passed as `vftwin simulate --gate` passes it")
    ap.add_argument("--params", action="append", default=[], metavar="NAME=VALUE",
                    help="twin parameter for every run (repeatable), e.g. roll_flat_tol_deg=0.5")
    a = ap.parse_args(argv)
    from feasibility_atlas import parse_params

    from vftwin.errors import InputError
    from vftwin.twin.params import TwinParams

    try:
        params = parse_params(a.params)
        if "grasp_offset" in params:
            raise InputError("--params grasp_offset: the runs set it (nominal and five offsets)")
        TwinParams.from_dict(0, {}, params)  # an unknown name or a bad value fails at once
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if a.catalog:  # the plan workers find the objects through the catalog's search path
        bad = [str(d) for d in a.catalog if not d.is_dir()]
        if bad:
            print(f"error: --catalog {', '.join(bad)}: no such folder", file=sys.stderr)
            return 2
        os.environ["VFTWIN_CATALOG"] = os.pathsep.join(
            [str(d.resolve()) for d in a.catalog]
            + [p for p in os.environ.get("VFTWIN_CATALOG", "").split(os.pathsep) if p])
    from vftwin.errors import VftwinError
    from vftwin.model.rules import DEFAULT_MODEL, load_model

    try:
        model = load_model(a.model or DEFAULT_MODEL).name  # an unknown name fails at once
    except VftwinError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    from vftwin.cli.app import catalog
    from vftwin.cli.campaign_cmds import resolve_targets

    targets = a.targets or [p.name for d in a.catalog for p in sorted(d.iterdir())
                            if (p / "object.json").is_file()]
    tasks = resolve_targets(targets, None) or catalog(None).task_ids()
    offsets = OFFSETS[:1] if a.gate else OFFSETS
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as pool:
        plans = [p for p in pool.map(_plan, [(t, model) for t in tasks])
                 if p.status == "solved"]
        jobs = [(p, a.arm, k, a.gate, params) for p in plans for k in range(len(offsets))]
        rows = list(pool.map(_trial, jobs))
    marks: dict[str, list[str]] = {}
    for task, _k, mark, _s, _w in sorted(rows):
        marks.setdefault(task, []).append(mark)
    sim = sum(r[3] for r in rows)
    wall = sum(r[4] for r in rows)
    out = {
        "arm": a.arm, "model": model, "offsets_m": [list(o) for o in offsets], "params": params,
        "criterion": "simulate --gate" if a.gate else "no drop, final overlap within 0.10",
        "planned": len(tasks), "solved": len(plans),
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
    print(f"{len(plans)} of {len(tasks)} tasks solved; criterion: {out['criterion']}")
    print(f"{a.arm}, model {model}: {out['passed']}/{out['trials']} trials pass; "
          f"all {len(offsets)} pass: "
          f"{len(out['reproducible_pass'])} tasks, none pass: {len(out['reproducible_fail'])}, "
          f"mixed: {len(marks) - len(out['reproducible_pass']) - len(out['reproducible_fail'])}"
          f"; {out['elapsed_s']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
