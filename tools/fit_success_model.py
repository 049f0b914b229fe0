"""Fit the per-primitive success model from feasibility-atlas output and check it held out.

    python tools/fit_success_model.py ATLAS.json ... [--dataset OUT.jsonl]
    python tools/fit_success_model.py --from-dataset vftwin/data/success/atlas_samples.jsonl
        [--out vftwin/data/success/reference.json] [--png docs/img/success_reliability.png]
        [--by seed|object] [--c 1.0] [--json]

ATLAS.json: documents of `tools/feasibility_atlas.py --out` (one per seed). Their samples
the planner's model calls feasible become rows (the step's features recomputed from the
planner's problem: vftwin/risk/fit.py); `--dataset` writes the rows (JSONL), `--from-dataset`
reads them instead of atlas documents. Prints the Brier score of held-out predictions (train
on every seed but one, predict it; or by object) against the training base rate's, overall
and per family, writes the reliability diagram (`--png`) and the model fitted on every row
(`--out`, JSON data; never a pickle). Exit 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.errors import InputError, exit_code  # noqa: E402

DEFAULT_DATASET = ROOT / "vftwin" / "data" / "success" / "atlas_samples.jsonl"


def read_rows(path: Path) -> list[dict[str, Any]]:
    from vftwin.risk.features import FAMILIES, FEATURES

    rows = []
    try:
        lines = path.read_text().splitlines()
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror or e}") from None
    for i, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
            ok = (r["family"] in FAMILIES and r["success"] in (0, 1)
                  and set(r["features"]) == set(FEATURES) and "seed" in r and "object" in r)
        except (ValueError, KeyError, TypeError):
            ok = False
        if not ok:
            raise InputError(f"{path}:{i}: not a dataset row (family, success 0/1, seed, "
                             "object, the features)")
        rows.append(r)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("atlases", nargs="*", type=Path, help="atlas JSON documents")
    ap.add_argument("--from-dataset", type=Path, help="read rows from this JSONL instead")
    ap.add_argument("--dataset", type=Path, help="write the rows (JSONL) here")
    ap.add_argument("--out", type=Path, help="write the fitted model (JSON) here")
    ap.add_argument("--png", type=Path, help="write the reliability diagram here")
    ap.add_argument("--by", choices=["seed", "object"], default="seed",
                    help="held-out groups (default: seed)")
    ap.add_argument("--c", type=float, default=None,
                    help="inverse L2 strength of the logistic regression (default 1.0)")
    ap.add_argument("--json", action="store_true", help="the scores as JSON on stdout")
    a = ap.parse_args(argv)
    return exit_code("fit_success_model", lambda: run(a))


def run(a: argparse.Namespace) -> int:
    from vftwin.risk import fit
    from vftwin.storage import atomic_write_json, atomic_write_text, read_json

    c_reg = fit.C_REG if a.c is None else a.c
    if not c_reg > 0:
        raise InputError(f"--c must be > 0, got {a.c}")
    if bool(a.atlases) == bool(a.from_dataset):
        raise InputError("give atlas documents or --from-dataset FILE (one of the two)")
    t0 = time.perf_counter()

    def progress(msg: str) -> None:
        print(f"[fit {time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)

    if a.from_dataset:
        rows = read_rows(a.from_dataset)
        hands = {r.get("hand", "reference") for r in rows}
        models = {r.get("planner_model", "physics") for r in rows}
    else:
        rows, hands, models = [], set(), set()
        for p in a.atlases:
            doc = read_json(p, "atlas document")
            hands.add(str(doc.get("hand")))
            models.add(str(doc.get("model")))
            rows += [{**r, "hand": doc.get("hand"), "planner_model": doc.get("model")}
                     for r in fit.dataset_rows(doc, progress)]
    if len(hands) != 1 or len(models) != 1:
        raise InputError(f"the samples mix hands {sorted(hands)} or planner models "
                         f"{sorted(models)}: fit one model per hand and planner model")
    hand, pmodel = hands.pop(), models.pop()
    if not rows:
        raise InputError("no sample the planner's model calls feasible was executed")
    if a.dataset:
        atomic_write_text(a.dataset, "".join(json.dumps(r, sort_keys=True) + "\n"
                                             for r in rows))
    ho = fit.held_out(rows, a.by, hand, pmodel, c_reg)
    preds = ho.pop("predictions")
    if a.png:
        fit.reliability_png(preds, a.png, f"success model, held out by {a.by} "
                            f"(hand {hand}, planner model {pmodel})")
    seeds = sorted({r["seed"] for r in rows})
    model = fit.fit(rows, hand, pmodel, meta={
        "fitted_on": {"seeds": seeds, "objects": sorted({r["object"] for r in rows})},
        "held_out": {"by": a.by, **ho["scores"]},
    }, c_reg=c_reg)
    if a.out:
        atomic_write_json(a.out, model.doc)
    if a.json:
        print(json.dumps({"rows": len(rows), **ho}))
        return 0
    print(f"{len(rows)} samples ({sum(1 - r['success'] for r in rows)} failures), "
          f"held out by {a.by}:")
    print(f"{'family':8s} {'n':>5s} {'fail':>5s} {'Brier':>7s} {'base':>7s} {'family':>7s}")
    for fam, s in ho["scores"].items():
        print(f"{fam:8s} {s['n']:5d} {s['failures']:5d} {s['brier']:7.4f} "
              f"{s['brier_base_rate']:7.4f} {s['brier_family_rate']:7.4f}")
    for f in ho["folds"]:
        print(f"  {a.by} {f[a.by]}: n {f['n']}, failures {f['failures']}, Brier {f['brier']:.4f} "
              f"(base rate {f['brier_base_rate']:.4f}, family rate "
              f"{f['brier_family_rate']:.4f})")
    print("Brier: the model's held-out score; base: the training samples' success share; "
          "family: each family's share in the training samples")
    return 0


if __name__ == "__main__":
    sys.exit(main())
