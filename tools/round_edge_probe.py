"""How a rounded object's plans depend on its edge radius (issue 31): plan files run in the
twin on copies of the plan's object that differ only in `shape.round_edges`, with the trial
seeds and draws a calibration uses (`trial_seed(seed, task, i)`, `sample_params`), so
`--radius` of the object's own value reproduces the calibration's twin trials.

    python tools/round_edge_probe.py PLAN [PLAN ...] --radius 0.004 --radius 0 ...
        [--noise robot ...] [--trials 4] [--seed 0] [--json]

A radius of 0 is the sharp box (Bullet's box primitive for an axis-aligned box), any other
radius the rounded convex mesh in slabs, as the twin builds it. One line per plan, profile and
radius: drops / trials and the primitives they dropped in. Exit 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.errors import InputError, VftwinError  # noqa: E402


def with_radius(doc: dict[str, Any], radius: float) -> dict[str, Any]:
    """A copy of a plan document whose object has edge radius `radius` (m)."""
    shape = doc.get("object_spec", {}).get("shape")
    if not isinstance(shape, dict) or shape.get("kind") != "box":
        raise InputError(f"plan {doc.get('task')!r}: its object is not a box with round_edges")
    out = json.loads(json.dumps(doc))
    out["object_spec"]["shape"]["round_edges"] = radius
    return out


def probe(
    doc: dict[str, Any], radius: float, profile: Any, trials: int, seed: int
) -> dict[str, Any]:
    """`trials` twin trials of the plan on the copy with `radius`, the calibration's seeds."""
    from vftwin.campaign.noise import sample_params
    from vftwin.campaign.seeds import trial_seed
    from vftwin.twin.plan_check import check_plan
    from vftwin.twin.trial import run_trial

    copy = with_radius(doc, radius)
    plan = check_plan(copy, "plan")
    rows = []
    for i in range(trials):
        s = trial_seed(seed, doc["task"], i)
        t0 = time.perf_counter()
        try:
            res = run_trial(plan, seed=s, params=sample_params(profile, s, copy))
        except VftwinError as e:  # an executor that gives up mid-step: counted, not a drop
            rows.append({"seed": s, "dropped": False, "error": str(e)})
            continue
        steps, k = res["steps"], res["drop_step"]
        prim = (
            steps[k]["primitive"]
            if res["dropped"] and k is not None and 0 <= k < len(steps)
            else None
        )
        rows.append(
            {
                "seed": s,
                "dropped": bool(res["dropped"]),
                "drop_step": k,
                "primitive": prim,
                "wall_s": round(time.perf_counter() - t0, 2),
            }
        )
    return {
        "task": doc["task"],
        "radius": radius,
        "trials": trials,
        "dropped": sum(r["dropped"] for r in rows),
        "errors": sum("error" in r for r in rows),
        "runs": rows,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", nargs="+", type=Path)
    ap.add_argument(
        "--radius",
        action="append",
        type=float,
        required=True,
        help="edge radius, m (repeatable; 0: the sharp box)",
    )
    ap.add_argument(
        "--noise",
        action="append",
        default=None,
        help="noise profile name or file (repeatable) [robot]",
    )
    ap.add_argument("--trials", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0, help="the calibration's seed [0]")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    try:
        from vftwin.campaign.noise import load_profile

        if a.trials < 1:
            raise InputError("--trials must be at least 1")
        if any(not 0 <= r <= 0.01 for r in a.radius):
            raise InputError("--radius must be in [0, 0.01] m (did you give mm?)")
        docs = []
        for p in a.plans:
            try:
                docs.append(json.loads(p.read_text()))
            except (OSError, ValueError) as e:
                raise InputError(f"{p}: not a readable plan file ({e})") from None
        out = []
        for name in a.noise or ["robot"]:
            profile = load_profile(name)
            for doc in docs:
                for r in a.radius:
                    res = {"noise": name, **probe(doc, r, profile, a.trials, a.seed)}
                    out.append(res)
                    if not a.json:
                        where = Counter(x["primitive"] for x in res["runs"] if x["dropped"])
                        print(
                            f"{name:>12} {res['task']:<28} r {r * 1000:4.1f} mm  "
                            f"{res['dropped']}/{res['trials']}"
                            + (f" ({res['errors']} errors)  " if res["errors"] else "  ")
                            + ", ".join(f"{k} {v}" for k, v in sorted(where.items())),
                            flush=True,
                        )
        if a.json:
            print(json.dumps({"results": out}))
    except VftwinError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
