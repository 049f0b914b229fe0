"""Today's plans against risk-aware plans in the twin: two validation campaigns on the same
tasks, trial seeds and noise, one planned with lambda 0 and one with --risk L, side by side.

    python tools/risk_campaign.py --risk 5 [--trials 2] [--seed 0] [--noise default]
        [--tasks square_prism/1 ...] [--workers 1] [--out DIR] [--json]

DIR/lambda0 and DIR/riskL are ordinary campaign folders (`vftwin validate` ones: report.md,
trials.jsonl, the plans); --resume-like: trials already there are not run again. Prints per
task and in total: drops, mean overlap per finger of the held trials, plan cost (the
primitives' costs) and the plan's predicted success (by the success model installed now).
`--sweep 0,5,10` plans only (no twin): per lambda the total plan cost and predicted success.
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
         workers: int, risk: float) -> dict[str, Any]:
    from vftwin.campaign import CampaignConfig, load_profile, run_campaign
    from vftwin.campaign.store import CampaignStore

    cfg = CampaignConfig(out=out, tasks=tasks, trials=trials, noise=load_profile(noise),
                         seed=seed, planner={"risk": risk} if risk else None,
                         resume=(out / "campaign.json").exists(), workers=workers)
    run_campaign(cfg)
    store = CampaignStore(out)
    recs = [r for r in store.records() if not r.get("error")]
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
                   "predicted_success": predicted(t, plan)}
    return rows


def predicted(task: str, plan: dict[str, Any]) -> float | None:
    """The plan's predicted success by the success model installed now (the plan file's own
    may come from an earlier model)."""
    from vftwin.planner.api import make_problem
    from vftwin.risk.cost import annotate

    if plan.get("status") != "solved" or not plan.get("steps"):
        return None
    p = make_problem(task, hand=plan.get("hand") or "reference",
                     model=plan.get("model") or "physics")
    from vftwin.twin.plan_check import check_plan

    tot = annotate(p, check_plan(plan), 0.0).totals
    return tot.predicted_success if tot else None


def _mean(xs: list[float]) -> float | None:
    return round(sum(xs) / len(xs), 4) if xs else None


def total(rows: dict[str, Any]) -> dict[str, Any]:
    n = sum(r["trials"] for r in rows.values())
    d = sum(r["drops"] for r in rows.values())
    held = {s: [r["overlap"][s] for r in rows.values() for _ in range(r["trials"] - r["drops"])
                if r["overlap"][s] is not None] for s in ("left", "right")}
    return {"trials": n, "drops": d, "overlap": {s: _mean(v) for s, v in held.items()},
            "cost": round(sum(r["cost"] or 0.0 for r in rows.values()), 6),
            "steps": sum(r["steps"] for r in rows.values())}


def sweep(lambdas: list[float], tasks: list[str] | None) -> list[dict[str, Any]]:
    """Plans only (no twin): per lambda, the paper tasks' total plan cost, steps and summed
    -log predicted success (what the risk term trades against the cost)."""
    from vftwin.model.catalog import Catalog
    from vftwin.planner.api import plan
    from vftwin.schemas.plan import Totals

    tasks = tasks or Catalog().task_ids()
    out = []
    for lam in lambdas:
        docs = [plan(t, risk=lam) for t in tasks]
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
    ap.add_argument("--noise", default="default")
    ap.add_argument("--tasks", nargs="*", default=None)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", type=Path, default=Path("risk_campaign"))
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--sweep", help="plans only: comma-separated lambdas (0,2,5,10)")
    a = ap.parse_args(argv)
    if a.sweep:
        try:
            lams = [float(x) for x in a.sweep.split(",")]
        except ValueError:
            print(f"risk_campaign: --sweep {a.sweep!r}: expected numbers, e.g. 0,5,10",
                  file=sys.stderr)
            return 2
        for r in sweep(lams, a.tasks):
            print(f"lambda {r['risk']:g}: {r['solved']} solved, cost {r['cost']:g}, steps "
                  f"{r['steps']}, sum -log P {r['minus_log_p']:.3f}, "
                  f"mean P per plan {r['mean_p']:.4f}")
        return 0
    try:
        if a.risk is None or not a.risk > 0 or a.trials < 1 or a.workers < 1:
            raise InputError("--risk must be > 0, --trials and --workers >= 1")
        sides = {"lambda0": side(a.out / "lambda0", a.tasks, a.trials, a.seed, a.noise,
                                 a.workers, 0.0),
                 f"risk{a.risk:g}": side(a.out / f"risk{a.risk:g}", a.tasks, a.trials, a.seed,
                                         a.noise, a.workers, a.risk)}
    except VftwinError as e:
        print(f"risk_campaign: {e}", file=sys.stderr)
        return e.exit_code
    doc = {k: {"tasks": v, "total": total(v)} for k, v in sides.items()}
    if a.json:
        print(json.dumps(doc))
        return 0
    (k0, s0), (k1, s1) = doc.items()
    print(f"{'task':28s} | {k0}: drops  ov L/R     cost  P  | {k1}: drops  ov L/R     cost  P")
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
    for k, s in doc.items():
        tt = s["total"]
        print(f"{k}: drops {tt['drops']}/{tt['trials']}, overlap {_f(tt['overlap']['left'])}/"
              f"{_f(tt['overlap']['right'])}, plan cost {tt['cost']:g}, steps {tt['steps']}")
    return 0


def _f(x: float | None, nd: int = 3) -> str:
    return "-" if x is None else f"{x:.{nd}f}"


if __name__ == "__main__":
    sys.exit(main())
