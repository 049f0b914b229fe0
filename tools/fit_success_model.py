"""Fit the per-primitive success model from feasibility-atlas output and campaign trials,
and check it held out.

    python tools/fit_success_model.py [ATLAS.json ...] [--dataset OUT.jsonl]
        [--campaign DIR ...] [--campaign-dataset OUT.jsonl]
    python tools/fit_success_model.py --from-dataset vftwin/data/success/atlas_samples.jsonl
        [--from-dataset vftwin/data/success/campaign_trials.jsonl]
        [--test-campaign DIR ... [--write-test-dataset OUT.jsonl] | --test-dataset FILE ...]
        [--label held|landed]
        [--out vftwin/data/success/reference.json] [--png docs/img/success_reliability.png]
        [--by seed|object] [--c 1.0] [--json]

ATLAS.json: documents of `tools/feasibility_atlas.py --out` (one per seed). Their samples
the planner's model calls feasible become rows (the step's features recomputed from the
planner's problem: vftwin/risk/fit.py); `--dataset` writes the rows (JSONL). `--campaign
DIR`: an open-loop `vftwin validate` folder; each plan step a trial reached becomes a row,
held or dropped there (vftwin/risk/trials.py), summed per seed, task and step
(`--campaign-dataset` writes them). `--from-dataset` reads rows of either kind instead.
`--label held` (default): success is "the step did not drop the object"; `landed`: "the
step landed within the atlas's tolerances" (atlas rows only).
Prints the Brier score of held-out predictions (train on every seed but one, predict it; or
by object) against the training base rate's, overall and per family; with `--test-campaign`
or `--test-dataset` also the model fitted on every training row scored on those rows (never
fitted on: e.g. fit on campaign seeds 4-15, score seeds 0-3). Writes the reliability diagram
(`--png`: of the test rows when given, else of the held-out folds) and the model fitted on
every training row (`--out`, JSON data; never a pickle). Exit 2 on bad input.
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
    """Dataset rows (JSONL): atlas rows (success 0/1) or campaign rows (n, drops)."""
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
            counted = (r["success"] in (0, 1) if r.get("source") != "campaign" else
                       0 <= int(r["drops"]) <= int(r["n"]))
            ok = (r["family"] in FAMILIES and counted
                  and set(r["features"]) == set(FEATURES) and "seed" in r and "object" in r)
        except (ValueError, KeyError, TypeError):
            ok = False
        if not ok:
            raise InputError(f"{path}:{i}: not a dataset row (family, success 0/1 or n and "
                             "drops, seed, object, the features of this vftwin)")
        rows.append(r)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("atlases", nargs="*", type=Path, help="atlas JSON documents")
    ap.add_argument("--from-dataset", type=Path, action="append", default=[],
                    help="read rows from this JSONL instead (repeatable)")
    ap.add_argument("--dataset", type=Path, help="write the atlas rows (JSONL) here")
    ap.add_argument("--campaign", type=Path, action="append", default=[],
                    help="an open-loop campaign folder to fit on (repeatable)")
    ap.add_argument("--campaign-dataset", type=Path,
                    help="write the --campaign rows (JSONL) here")
    ap.add_argument("--test-campaign", type=Path, action="append", default=[],
                    help="an open-loop campaign folder to score on, never fitted on")
    ap.add_argument("--test-dataset", type=Path, action="append", default=[],
                    help="dataset rows to score on, never fitted on (repeatable)")
    ap.add_argument("--write-test-dataset", type=Path,
                    help="write the --test-campaign rows (JSONL) here")
    ap.add_argument("--label", choices=["held", "landed"], default="held",
                    help="what success means (default: held, the step did not drop)")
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
    from vftwin.risk import fit, trials
    from vftwin.storage import atomic_write_json, atomic_write_text, read_json

    c_reg = fit.C_REG if a.c is None else a.c
    if not c_reg > 0:
        raise InputError(f"--c must be > 0, got {a.c}")
    if not (a.atlases or a.campaign or a.from_dataset):
        raise InputError("nothing to fit on: give atlas documents, campaign folders "
                         "(--campaign DIR) or datasets (--from-dataset FILE)")
    t0 = time.perf_counter()

    def progress(msg: str) -> None:
        print(f"[fit {time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)

    rows: list[dict[str, Any]] = []
    for p in a.from_dataset:
        rows += read_rows(p)
    atlas_rows: list[dict[str, Any]] = []
    for p in a.atlases:
        doc = read_json(p, "atlas document")
        atlas_rows += [{**r, "hand": doc.get("hand"), "planner_model": doc.get("model")}
                       for r in fit.dataset_rows(doc, progress)]
    camp_rows: list[dict[str, Any]] = []
    for p in a.campaign:
        camp_rows += trials.aggregate(trials.campaign_rows(p, progress))
    rows += atlas_rows + camp_rows
    test: list[dict[str, Any]] = []
    for p in a.test_dataset:
        test += read_rows(p)
    test_camp: list[dict[str, Any]] = []
    for p in a.test_campaign:
        test_camp += trials.aggregate(trials.campaign_rows(p, progress))
    test += test_camp
    hands = {r.get("hand", "reference") for r in rows + test}
    models = {r.get("planner_model", "physics") for r in rows + test}
    if len(hands) != 1 or len(models) != 1:
        raise InputError(f"the samples mix hands {sorted(hands)} or planner models "
                         f"{sorted(models)}: fit one model per hand and planner model")
    hand, pmodel = hands.pop(), models.pop()
    if not rows:
        raise InputError("no sample the planner's model calls feasible was executed")
    if a.dataset:
        atomic_write_text(a.dataset, _jsonl(atlas_rows))
    if a.campaign_dataset:
        atomic_write_text(a.campaign_dataset, _jsonl(camp_rows))
    if a.write_test_dataset:
        atomic_write_text(a.write_test_dataset, _jsonl(test_camp))
    units = fit.unit_rows(rows, a.label)
    ho = fit.held_out(units, a.by, hand, pmodel, c_reg)
    preds = ho.pop("predictions")
    sources = sorted({r["source"] for r in units})
    meta: dict[str, Any] = {
        "fitted_on": {s: {"seeds": sorted({r["seed"] for r in units if r["source"] == s}),
                          "objects": sorted({r["object"] for r in units
                                             if r["source"] == s})} for s in sources},
        "held_out": {"by": a.by, **ho["scores"]},
    }
    model = fit.fit(units, hand, pmodel, meta=meta, c_reg=c_reg, label=a.label)
    tested = None
    if test:
        tunits = fit.unit_rows(test, a.label)
        tested = fit.scored(model, units, tunits)
        tpreds = tested.pop("predictions")
        tsrc = sorted({r["source"] for r in tunits})
        model.doc["tested_on"] = {
            **{s: {"seeds": sorted({r["seed"] for r in tunits if r["source"] == s})}
               for s in tsrc}, **tested["scores"]}
    if a.png:
        if tested is not None:
            fit.reliability_png(tpreds, a.png, f"success ({a.label}) model on test rows never "
                                f"fitted on (hand {hand}, planner model {pmodel})")
        else:
            fit.reliability_png(preds, a.png, f"success ({a.label}) model, held out by {a.by} "
                                f"(hand {hand}, planner model {pmodel})")
    if a.out:
        atomic_write_json(a.out, model.doc)
    if a.json:
        print(json.dumps({"rows": len(units), **ho,
                          "tested": None if tested is None else tested["scores"]}))
        return 0
    print(f"{len(units)} samples ({sum(1 - r['success'] for r in units)} failures, label "
          f"{a.label}), held out by {a.by}:")
    _table(ho["scores"])
    for f in ho["folds"]:
        print(f"  {a.by} {f[a.by]}: n {f['n']}, failures {f['failures']}, Brier {f['brier']:.4f} "
              f"(base rate {f['brier_base_rate']:.4f}, family rate "
              f"{f['brier_family_rate']:.4f})")
    if tested is not None:
        print(f"fitted on every training row, scored on {len(tunits)} test rows never fitted on:")
        _table(tested["scores"])
    print("Brier: the model's held-out score; base: the training samples' success share; "
          "family: each family's share in the training samples; AUC: failures ranked by the "
          "model's 1 - p (0.5: no better than chance)")
    return 0


def _jsonl(rows: list[dict[str, Any]]) -> str:
    return "".join(json.dumps(r, sort_keys=True) + "\n" for r in rows)


def _table(scores: dict[str, Any]) -> None:
    print(f"{'family':8s} {'n':>6s} {'fail':>5s} {'Brier':>8s} {'base':>8s} {'family':>8s} "
          f"{'AUC':>6s}")
    for fam, s in scores.items():
        auc = "-" if s.get("auc") is None else f"{s['auc']:.3f}"
        print(f"{fam:8s} {s['n']:6d} {s['failures']:5d} {s['brier']:8.5f} "
              f"{s['brier_base_rate']:8.5f} {s['brier_family_rate']:8.5f} {auc:>6s}")


if __name__ == "__main__":
    sys.exit(main())
