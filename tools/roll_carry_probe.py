"""Does a rotation that lands a pad near its fingertip leave a grasp that pad can carry?
(issue 9). For each object: model-feasible rotations from the atlas's pool of lattice states,
grouped by where the torque pad's contact lands (d, its distance from the joint; d_max is
10 mm in from the tip), each followed by a model-feasible slide of the position finger, in
which the torque pad carries the object alone (the step where the paper plans' tip landings
dropped in the default campaign). Each two-step plan runs in the nominal twin and under
`--noise` draws; the table gives drops per landing d.

    python tools/roll_carry_probe.py [OBJECT ...] [--per 2] [--seeds 0 11 22 33]
        [--noise default] [--d-min 0.095] [--workers 2] [--jsonl FILE]

Seed 0 is the nominal world; other seeds draw the noise profile as a campaign does. Exit 2 on
bad input.
"""

from __future__ import annotations

import argparse
import json
import random
import sys
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.errors import VftwinError  # noqa: E402

ROLLING_OBJECTS = ("hexagonal_prism_short", "hexagonal_prism_tall", "rectangular_prism_curved",
                   "rectangular_prism_large", "rectangular_prism_small", "square_prism")


def _run(job: tuple[Any, int, str]) -> dict[str, Any]:
    from vftwin.campaign.noise import load_profile, sample_params
    from vftwin.twin.trial import run_trial

    plan, seed, noise = job
    params = sample_params(load_profile(noise), seed, plan.to_json()) if seed > 0 else None
    try:
        return run_trial(plan, arm="panda", seed=seed, params=params)
    except VftwinError as e:
        return {"error": str(e)}


def two_step_plans(name: str, per: int, d_min: float) -> list[tuple[Any, dict]]:
    """(plan document, description) of rotation + slide pairs of one object, at most `per`
    per (landing d of the torque pad, rotation sense)."""
    from vftwin.atlas.sampling import Lattice
    from vftwin.model.catalog import Catalog
    from vftwin.model.grasp import rnd
    from vftwin.model.hand import load_hand
    from vftwin.planner.planfile import build_plan, snapshot
    from vftwin.planner.search import SearchResult

    lat = Lattice(Catalog([]).load(name), load_hand("reference"))
    p = lat.problem
    prims = {x.name: x for x in p.primitives}
    groups: dict[tuple[float, str], list] = defaultdict(list)
    for s in lat.pool(random.Random(name), walks=200):
        for rot, pos, tq in (("rotate_cw", "left", "right"), ("rotate_ccw", "right", "left")):
            child, why = lat.verdict(prims[rot], s)
            if child is None or why or child.d(tq) < d_min - 1e-9:
                continue
            for sl in (f"slide_{pos}_up", f"slide_{pos}_down"):
                c2, why2 = lat.verdict(prims[sl], child)
                if c2 is not None and not why2:
                    groups[(rnd(child.d(tq)), rot)].append((s, child, c2, sl))
    rng = random.Random(1)
    out = []
    for (d_tq, rot), cands in sorted(groups.items()):
        rng.shuffle(cands)
        for s, child, c2, sl in cands[:per]:
            res = SearchResult("solved", [rot, sl], [s, child, c2],
                               float(prims[rot].cost(p) + prims[sl].cost(p)))
            doc = build_plan(p, res, strategy="probe", heuristic="none", weight=1.0)
            doc = doc.model_copy(update={"start": snapshot(p, s)})
            out.append((doc, {"object": name, "rotation": rot, "slide": sl,
                              "d_torque": d_tq, "before": [s.d_left, s.d_right, s.z]}))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("objects", nargs="*", default=list(ROLLING_OBJECTS))
    ap.add_argument("--per", type=int, default=2, help="pairs per landing d and sense")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 11, 22, 33])
    ap.add_argument("--noise", default="default")
    ap.add_argument("--d-min", type=float, default=0.095, help="lowest landing d, m")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--jsonl", type=Path, help="one line per run")
    a = ap.parse_args(argv)
    if a.per < 1 or a.workers < 1 or any(s < 0 for s in a.seeds):
        print("error: --per and --workers must be >= 1, seeds >= 0", file=sys.stderr)
        return 2
    try:
        jobs, meta = [], []
        for name in a.objects:
            for doc, desc in two_step_plans(name, a.per, a.d_min):
                for seed in a.seeds:
                    jobs.append((doc, seed, a.noise))
                    meta.append({**desc, "seed": seed})
    except VftwinError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{len(jobs)} runs", file=sys.stderr)
    table: dict[tuple[str, float], list[int]] = defaultdict(lambda: [0, 0])
    sink = a.jsonl.open("w") if a.jsonl else None
    with ProcessPoolExecutor(a.workers) as pool:
        for i, (m, r) in enumerate(zip(meta, pool.map(_run, jobs), strict=True)):
            m["outcome"] = ("error: " + r["error"] if "error" in r else
                            f"drop at step {r['drop_step']}" if r["dropped"] else "held")
            m["events"] = r.get("events", [])
            cell = table[(m["object"], m["d_torque"])]
            cell[0] += m["outcome"].startswith("drop")
            cell[1] += 1
            if sink:
                sink.write(json.dumps(m) + "\n")
            if (i + 1) % 20 == 0:
                print(f"{i + 1}/{len(jobs)} runs", file=sys.stderr)
    if sink:
        sink.close()
    ds = sorted({d for _, d in table})
    print("drops / runs by the torque pad's landing d (mm)")
    print("object".ljust(26) + "".join(f"{d * 1e3:>9.0f}" for d in ds))
    for name in a.objects:
        print(name.ljust(26) + "".join(
            f"{table[(name, d)][0]:>4}/{table[(name, d)][1]:<4}" if (name, d) in table
            else f"{'-':>9}" for d in ds))
    tot = {d: [sum(v[k] for (o, dd), v in table.items() if dd == d) for k in (0, 1)] for d in ds}
    print("all".ljust(26) + "".join(f"{tot[d][0]:>4}/{tot[d][1]:<4}" for d in ds))
    return 0


if __name__ == "__main__":
    sys.exit(main())
