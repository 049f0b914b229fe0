"""Today's plans against risk-aware plans in the twin: two validation campaigns on the same
tasks, trial seeds and noise, one planned with lambda 0 and one with --risk L, side by side.

    python tools/risk_campaign.py --risk 5 [--trials 2] [--seed 0 | --seeds 0,1,2,3]
        [--closed-loop] [--lambda0-from DIR_WITH_{seed}] [--noise default]
        [--tasks square_prism/1 ...] [--catalog DIR] [--random N [--random-seed S]]
        [--workers 1] [--out DIR] [--json]

DIR/lambda0 and DIR/riskL (with --seeds: DIR/sS/lambda0, DIR/sS/riskL) are ordinary
campaign folders (`vftwin validate` ones: report.md, trials.jsonl, the plans); --resume-like:
trials already there are not run again. `--closed-loop`: both sides' trials run by the
re-planning controller (vftwin/control), which re-plans with its plan's lambda.
`--lambda0-from`: the lambda-0 side is that campaign folder (`{seed}` replaced), read, not run
(e.g. today's `vftwin validate --out` runs). Prints per task and in total: drops, mean
overlap per finger of the held trials, plan cost (the primitives' costs) and the plan's
predicted success (by the success model installed now); per side and in total the loop's
statistics (steps, final contact error medians: vftwin/control/report.py).
`--sweep 0,5,10` plans only (no twin): per lambda the total plan cost and predicted success.
`--random N`: N random objects with one random task each (vftwin/planner/bench_objects.py,
the generator the random atlas uses; drawn with --random-seed) written to DIR/catalog (kept
when it is there: the same objects on every run), and the campaigns run their tasks only;
`--catalog DIR`: an extra catalog folder (its tasks named with --tasks).
Exit 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.errors import InputError, VftwinError  # noqa: E402


def side(out: Path, tasks: list[str] | None, trials: int, seed: int, noise: str,
         workers: int, risk: float, loop: str = "open", run: bool = True,
         catalog_dirs: list[str] | None = None) -> dict[str, Any]:
    from vftwin.campaign import CampaignConfig, load_profile, run_campaign
    from vftwin.campaign.store import CampaignStore

    if run:
        cfg = CampaignConfig(out=out, tasks=tasks, trials=trials, noise=load_profile(noise),
                             seed=seed, planner={"risk": risk} if risk else None,
                             resume=(out / "campaign.json").exists(), workers=workers,
                             loop=loop, catalog_dirs=list(catalog_dirs or []))
        job = None
        if loop == "closed":
            from vftwin.control.closed_loop import closed_loop_job as job
        run_campaign(cfg, closed_loop_job=job)
    elif not (out / "trials.jsonl").is_file():
        raise InputError(f"--lambda0-from: {out} is not a campaign folder with trials")
    store = CampaignStore(out)
    recs = [r for r in store.records() if not r.get("error")]
    if tasks:
        recs = [r for r in recs if r["task"] in tasks]
    names = sorted({r["task"] for r in recs} | set(tasks or []))
    rows = {}
    for t in names:
        rs = [r for r in recs if r["task"] == t]
        plan = store.load_plan(t) or {}
        tot = plan.get("totals") or {}
        held = [r for r in rs if not r.get("dropped")]
        rows[t] = {"trials": len(rs), "drops": len(rs) - len(held),
                   "overlap": {s: _mean([float(r["overlap"][s]) for r in held])
                               for s in ("left", "right")},
                   "cost": tot.get("cost"), "steps": len(plan.get("steps", [])),
                   "predicted_success": predicted(t, plan, catalog_dirs)}
    return {"tasks": rows, "records": recs,
            "plans": {t: store.load_plan(t) for t in names}}


def predicted(task: str, plan: dict[str, Any], catalog_dirs: list[str] | None = None
              ) -> float | None:
    """The plan's predicted success by the success model installed now (the plan file's own
    may come from an earlier model)."""
    from vftwin.planner.api import make_problem
    from vftwin.risk.cost import annotate

    if plan.get("status") != "solved" or not plan.get("steps"):
        return None
    p = make_problem(task, hand=plan.get("hand") or "reference",
                     model=plan.get("model") or "physics", catalog_dirs=catalog_dirs)
    from vftwin.twin.plan_check import check_plan

    tot = annotate(p, check_plan(plan), 0.0).totals
    return tot.predicted_success if tot else None


def random_catalog(folder: Path, n: int, seed: int) -> list[str]:
    """The task ids of `n` random objects with one random task each that today's planner
    solves with at least one step (the random atlas's generator, families in turn; up to
    6 n drawn, the first n such kept: both sides of a campaign need a plan, and a start
    already in the goals compares nothing) in the catalog folder `folder`,
    written there first when it has none (so a resumed or repeated run sees the same
    objects)."""
    if not any(folder.glob("r[0-9][0-9][0-9]_*/object.json")):
        import shutil

        import numpy as np

        from vftwin.model.hand import load_hand
        from vftwin.planner import bench_objects as bo
        from vftwin.planner.api import plan
        from vftwin.storage import atomic_write_text

        specs = bo.random_specs(6 * n, [1] * (6 * n), np.random.default_rng(seed),
                                load_hand("reference"))
        kept = 0
        for _, spec in specs:
            if kept >= n or not spec.get("tasks"):
                continue
            where = folder / spec["name"]
            where.mkdir(parents=True, exist_ok=True)
            atomic_write_text(where / "object.json", json.dumps(spec, indent=1) + "\n")
            docs = [plan(f"{spec['name']}/{t}", catalog_dirs=[folder]) for t in spec["tasks"]]
            if not any(d.status == "solved" and d.steps for d in docs):
                shutil.rmtree(where)
                continue
            kept += 1
    out = []
    for f in sorted(folder.glob("r[0-9][0-9][0-9]_*/object.json")):
        spec = json.loads(f.read_text())
        out += [f"{spec['name']}/{t}" for t in sorted(spec.get("tasks") or {})]
    if not out:
        raise InputError(f"{folder}: no random object with a task")
    return out


def _mean(xs: list[float]) -> float | None:
    return round(sum(xs) / len(xs), 4) if xs else None


def total(rows: dict[str, Any], records: list[dict[str, Any]] | None = None,
          plans: dict[str, Any] | None = None) -> dict[str, Any]:
    """Drops, overlap, plan cost and steps summed over tasks; with the records, the loop's
    statistics too (vftwin/control/report.py: steps executed, final contact errors)."""
    n = sum(r["trials"] for r in rows.values())
    d = sum(r["drops"] for r in rows.values())
    held = {s: [r["overlap"][s] for r in rows.values() for _ in range(r["trials"] - r["drops"])
                if r["overlap"][s] is not None] for s in ("left", "right")}
    # what the success model expected: each plan's trials times 1 - its predicted success
    expected = sum(r["trials"] * (1.0 - r["predicted_success"]) for r in rows.values()
                   if r["predicted_success"] is not None)
    out = {"trials": n, "drops": d, "predicted_drops": round(expected, 2),
           "overlap": {s: _mean(v) for s, v in held.items()},
           "cost": round(sum(r["cost"] or 0.0 for r in rows.values()), 6),
           "steps": sum(r["steps"] for r in rows.values())}
    if records is not None:
        from vftwin.control.report import loop_stats

        st = loop_stats(records, plans)
        out["loop"] = {k: st[k] for k in ("steps", "final_position_error_mm",
                                          "final_orientation_error_deg", "goal_reached",
                                          "replans")}
    return out


def sweep(lambdas: list[float], tasks: list[str] | None,
          catalog_dirs: list[str] | None = None) -> list[dict[str, Any]]:
    """Plans only (no twin): per lambda, the paper tasks' total plan cost, steps and summed
    -log predicted success (what the risk term trades against the cost)."""
    from vftwin.model.catalog import Catalog
    from vftwin.planner.api import plan
    from vftwin.schemas.plan import Totals

    tasks = tasks or Catalog().task_ids()
    out = []
    for lam in lambdas:
        docs = [plan(t, risk=lam, catalog_dirs=catalog_dirs) for t in tasks]
        ok = [(d, d.totals or Totals()) for d in docs if d.status == "solved"]
        out.append({"risk": lam, "solved": len(ok),
                    "cost": round(sum(t.cost or 0.0 for _, t in ok), 6),
                    "steps": sum(len(d.steps) for d, _ in ok),
                    "minus_log_p": round(sum(-math.log(t.predicted_success or 1.0)
                                             for d, t in ok if d.steps), 4),
                    "mean_p": round(sum(1.0 if t.predicted_success is None
                                        else t.predicted_success for _, t in ok)
                                    / max(1, len(ok)), 4),
                    })
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--risk", type=float, default=None, help="lambda of the risk-aware side")
    ap.add_argument("--trials", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seeds", help="comma-separated campaign seeds (0,1,2,3): one pair each")
    ap.add_argument("--closed-loop", action="store_true",
                    help="both sides closed loop (the re-planning controller)")
    ap.add_argument("--lambda0-from", help="the lambda-0 side's campaign folder, {seed} "
                    "replaced; read, not run")
    ap.add_argument("--noise", default="default")
    ap.add_argument("--tasks", nargs="*", default=None)
    ap.add_argument("--catalog", action="append", default=[], help="extra catalog folder")
    ap.add_argument("--random", type=int, metavar="N",
                    help="N random objects, one random task each (written to OUT/catalog)")
    ap.add_argument("--random-seed", type=int, default=32)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", type=Path, default=Path("risk_campaign"))
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--sweep", help="plans only: comma-separated lambdas (0,2,5,10)")
    a = ap.parse_args(argv)
    if a.random is not None:
        try:
            if a.random < 1 or a.tasks:
                raise InputError("--random N needs N >= 1 and no --tasks")
            a.tasks = random_catalog(a.out / "catalog", a.random, a.random_seed)
        except VftwinError as e:
            print(f"risk_campaign: {e}", file=sys.stderr)
            return e.exit_code
        a.catalog.append(str(a.out / "catalog"))
    if a.sweep:
        try:
            lams = [float(x) for x in a.sweep.split(",")]
        except ValueError:
            print(f"risk_campaign: --sweep {a.sweep!r}: expected numbers, e.g. 0,5,10",
                  file=sys.stderr)
            return 2
        for r in sweep(lams, a.tasks, a.catalog):
            print(f"lambda {r['risk']:g}: {r['solved']} solved, cost {r['cost']:g}, steps "
                  f"{r['steps']}, sum -log P {r['minus_log_p']:.3f}, "
                  f"mean P per plan {r['mean_p']:.4f}")
        return 0
    try:
        if a.risk is None or not a.risk > 0 or a.trials < 1 or a.workers < 1:
            raise InputError("--risk must be > 0, --trials and --workers >= 1")
        try:
            seeds = [int(x) for x in a.seeds.split(",")] if a.seeds else [a.seed]
        except ValueError:
            raise InputError(f"--seeds {a.seeds!r}: expected integers, e.g. 0,1,2,3") from None
        loop = "closed" if a.closed_loop else "open"
        k1 = f"risk{a.risk:g}"
        per_seed = {}
        for seed in seeds:
            root = a.out / f"s{seed}" if a.seeds else a.out
            lam0 = Path(a.lambda0_from.format(seed=seed)) if a.lambda0_from else root / "lambda0"
            per_seed[seed] = {
                "lambda0": side(lam0, a.tasks, a.trials, seed, a.noise, a.workers, 0.0, loop,
                                run=not a.lambda0_from, catalog_dirs=a.catalog),
                k1: side(root / k1, a.tasks, a.trials, seed, a.noise, a.workers, a.risk, loop,
                         catalog_dirs=a.catalog)}
    except VftwinError as e:
        print(f"risk_campaign: {e}", file=sys.stderr)
        return e.exit_code
    doc = {"loop": loop, "seeds": {}}
    for seed, sides in per_seed.items():
        doc["seeds"][seed] = {k: {"tasks": v["tasks"], "total": total(v["tasks"], v["records"],
                                                                      v["plans"])}
                              for k, v in sides.items()}
    doc["total"] = {}
    for k in ("lambda0", k1):
        rows = {f"{s}:{t}": r for s, sides in per_seed.items()
                for t, r in sides[k]["tasks"].items()}
        recs = [r for sides in per_seed.values() for r in sides[k]["records"]]
        plans = {t: p for sides in per_seed.values() for t, p in sides[k]["plans"].items()}
        doc["total"][k] = total(rows, recs, plans)
    if a.json:
        print(json.dumps(doc))
        return 0
    for seed, sd in doc["seeds"].items():
        (n0, s0), (n1, s1) = sd.items()
        print(f"== seed {seed}, {loop} loop")
        print(f"{'task':28s} | {n0}: drops  ov L/R     cost  P  | {n1}: drops  ov L/R     cost  P")
        for t in s0["tasks"]:
            cells = []
            for s in (s0, s1):
                r = s["tasks"].get(t)
                if r is None:
                    cells.append("-")
                    continue
                ov = r["overlap"]
                cells.append(f"{r['drops']}/{r['trials']} {_f(ov['left'])}/{_f(ov['right'])} "
                             f"{_f(r['cost'], 1):>6s} {_f(r['predicted_success'])}")
            print(f"{t:28s} | {cells[0]:34s} | {cells[1]}")
        for k, s in sd.items():
            print(f"seed {seed} {k}: {_line(s['total'])}")
    for k, tt in doc["total"].items():
        print(f"all seeds {k}: {_line(tt)}")
    return 0


def _line(tt: dict[str, Any]) -> str:
    lp = tt.get("loop") or {}
    pos = (lp.get("final_position_error_mm") or {}).get("median")
    ang = (lp.get("final_orientation_error_deg") or {}).get("median")
    steps = (lp.get("steps") or {}).get("mean")
    return (f"drops {tt['drops']}/{tt['trials']} (predicted {tt['predicted_drops']:.1f}), "
            f"overlap {_f(tt['overlap']['left'])}/"
            f"{_f(tt['overlap']['right'])}, plan cost {tt['cost']:g}, plan steps {tt['steps']}, "
            f"steps executed {_f(steps, 2)}, final error median {_f(pos, 2)} mm / "
            f"{_f(ang, 2)} deg, goal reached {lp.get('goal_reached', '-')}")


def _f(x: float | None, nd: int = 3) -> str:
    return "-" if x is None else f"{x:.{nd}f}"


if __name__ == "__main__":
    sys.exit(main())
