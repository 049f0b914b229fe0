"""Fitting the success model from feasibility-atlas documents (tools/feasibility_atlas.py
--out): one row per sample the planner's model calls feasible and the twin ran from its
start grasp, the step's features recomputed from the planner's own problem (so they are the
ones the risk cost sees), a logistic regression (scikit-learn), and held-out checks.

Left out: samples the model refuses (the planner never takes such a step, and their
commands are the atlas's unchecked ones) and samples whose start grasp the twin did not
establish (`no_start_grasp`: in a plan, a step starts where the step before it ended).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from vftwin.errors import InputError
from vftwin.model.grasp import GraspState
from vftwin.risk.features import (
    ENGAGEMENT_BINS,
    FAMILIES,
    FEATURES,
    column_names,
    row,
    step_features,
)
from vftwin.risk.model import SUCCESS_SCHEMA, SuccessModel, model_from_doc

EXCLUDED_KINDS = ("no_start_grasp",)
# what a row's success means: "held" (the step did not drop the object: an atlas sample
# whose outcome is not `drop`, a campaign trial that did not drop at this step) or "landed"
# (an atlas sample within the atlas's tolerances; campaign trials do not say)
LABELS = ("held", "landed")
C_REG = 1.0  # scikit-learn's inverse L2 strength on standardised columns


def dataset_rows(
    doc: dict[str, Any], progress: Callable[[str], None] | None = None
) -> list[dict[str, Any]]:
    """The rows of one atlas document (schema vftwin-atlas/1)."""
    from vftwin.atlas.sampling import Lattice
    from vftwin.model.catalog import Catalog
    from vftwin.model.hand import load_hand

    if not isinstance(doc, dict) or doc.get("schema") != "vftwin-atlas/1":
        raise InputError("not a feasibility-atlas document (schema vftwin-atlas/1)")
    hand = load_hand(str(doc["hand"]))
    out: list[dict[str, Any]] = []
    for name, rec in doc["objects"].items():
        if progress:
            progress(f"features of {name} (seed {doc['seed']})")
        lat = Lattice(Catalog().load(name), hand, float(doc["resolution"]), str(doc["model"]))
        p = lat.problem
        prims = {q.name: q for q in p.primitives}
        for smp in rec["samples"]:
            oc = smp.get("outcome")
            if not smp["model_feasible"] or oc is None or oc.get("kind") in EXCLUDED_KINDS:
                continue
            st = smp["state"]
            gid = p.space.grasp_id(st["left_face"], np.asarray(st["distal"], dtype=float))
            before = GraspState(gid, float(st["d_left"]), float(st["d_right"]), float(st["z"]))
            prim = prims[smp["primitive"]]
            after = prim.successor(p, before)
            if after is None:  # the atlas's model said feasible: a changed model
                raise InputError(
                    f"{name}: {prim.name} from {st} has no successor now: the "
                    "atlas was made with another planner model; run it again"
                )
            out.append(
                {
                    "seed": int(doc["seed"]),
                    "object": name,
                    "family": smp["family"],
                    "primitive": prim.name,
                    "success": int(oc["twin"] == "success"),
                    "kind": oc.get("kind"),
                    "features": {
                        k: round(v, 6) for k, v in step_features(p, before, after).items()
                    },
                }
            )
    return out


def unit_rows(rows: Iterable[dict[str, Any]], label: str) -> list[dict[str, Any]]:
    """One row per sample with `success` the label's 0/1: an atlas row as it is (label
    held: success unless its outcome was a drop), a campaign row (`n` trials reached the
    step, `drops` dropped there: vftwin/risk/trials.py) as n rows."""
    if label not in LABELS:
        raise InputError(f"label must be one of {', '.join(LABELS)}, got {label!r}")
    out: list[dict[str, Any]] = []
    for r in rows:
        if r.get("source") == "campaign":
            if label != "held":
                raise InputError(
                    "campaign trials only say whether a step held the object: "
                    "fit them with label held"
                )
            n, drops = int(r["n"]), int(r["drops"])
            base = {k: v for k, v in r.items() if k not in ("n", "drops")}
            out += [{**base, "success": 0} for _ in range(drops)]
            out += [{**base, "success": 1} for _ in range(n - drops)]
        else:
            ok = r.get("kind") != "drop" if label == "held" else bool(r["success"])
            out.append({**r, "source": "atlas", "success": int(ok)})
    return out


def _xy(rows: Sequence[dict[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    X = np.array([row(r["family"], r["features"]) for r in rows], dtype=float)
    y = np.array([int(r["success"]) for r in rows], dtype=int)
    return X, y


def fit(
    rows: Sequence[dict[str, Any]],
    hand: str,
    planner_model: str,
    meta: dict[str, Any] | None = None,
    c_reg: float = C_REG,
    label: str = "landed",
) -> SuccessModel:
    """A logistic regression on standardised columns (one intercept and slope set per
    family); a training set of one class only gives a constant model at its rate."""
    from sklearn.linear_model import LogisticRegression
    from sklearn.preprocessing import StandardScaler

    if not rows:
        raise InputError("no samples to fit a success model on")
    X, y = _xy(rows)
    sc = StandardScaler().fit(X)
    scale = np.where(sc.scale_ > 0, sc.scale_, 1.0)
    base = float(y.mean())
    if len(set(y.tolist())) < 2:
        coef, icpt = np.zeros(X.shape[1]), _logit(base)
    else:
        lr = LogisticRegression(C=c_reg, max_iter=5000).fit((X - sc.mean_) / scale, y)
        coef, icpt = lr.coef_[0], float(lr.intercept_[0])
    fams = sorted({r["family"] for r in rows})
    doc = {
        "schema": SUCCESS_SCHEMA,
        "hand": hand,
        "planner_model": planner_model,
        "label": label,
        "method": f"scikit-learn LogisticRegression(C={c_reg}) on standardised columns; "
        "one intercept and one slope per input (the features and the engagement "
        "bins) for each family",
        "c_reg": c_reg,
        "features": FEATURES,
        "engagement_bins": list(ENGAGEMENT_BINS),
        "families": fams,
        "columns": column_names(),
        "mean": [round(float(v), 9) for v in sc.mean_],
        "scale": [round(float(v), 9) for v in scale],
        "coef": [round(float(v), 9) for v in coef],
        "intercept": round(icpt, 9),
        "base_rate": round(base, 9),
        "samples": len(rows),
        "successes": int(y.sum()),
        **(meta or {}),
    }
    return model_from_doc(doc, "the fitted model")


def _logit(p: float) -> float:
    p = min(1 - 1e-6, max(1e-6, p))
    return math.log(p / (1 - p))


def predict(m: SuccessModel, rows: Iterable[dict[str, Any]]) -> np.ndarray:
    return np.array([m.p_success(r["family"], r["features"]) for r in rows], dtype=float)


def brier(p: np.ndarray, y: np.ndarray) -> float:
    return float(np.mean((p - y) ** 2)) if len(y) else float("nan")


def _group(r: dict[str, Any], by: str) -> Any:
    """A row's held-out group: its seed within its source (atlas seeds and campaign seeds
    are different draws), or its object."""
    if by == "seed" and r.get("source") == "campaign":
        return f"campaign {r['seed']}"
    return r[by] if by != "seed" or "source" not in r else f"atlas {r['seed']}"


def auc(p: np.ndarray, y: np.ndarray) -> float | None:
    """The area under the ROC curve of failures ranked by 1 - p (scikit-learn): the chance
    that a failed step is predicted riskier than a successful one; None with one class.
    With failures this rare the Brier score is nearly the base rate's whatever the model,
    so the ranking is what tells a model that sees them from one that does not."""
    from sklearn.metrics import roc_auc_score

    if len(set(y.tolist())) < 2:
        return None
    return round(float(roc_auc_score(1 - y, 1 - p)), 4)


def held_out(
    rows: Sequence[dict[str, Any]], by: str, hand: str, planner_model: str, c_reg: float = C_REG
) -> dict[str, Any]:
    """Train on every group of `by` ("seed" or "object") but one, predict that one; the
    out-of-group predictions pooled: the model's Brier score and the training base rate's,
    overall and per family."""
    groups = sorted({_group(r, by) for r in rows}, key=str)
    if len(groups) < 2:
        raise InputError(f"held-out by {by} needs at least two {by}s, got {groups}")
    preds: list[tuple[dict[str, Any], float, float]] = []
    folds = []
    for gval in groups:
        train = [r for r in rows if _group(r, by) != gval]
        test = [r for r in rows if _group(r, by) == gval]
        m = fit(train, hand, planner_model, c_reg=c_reg)
        p = predict(m, test)
        y = np.array([r["success"] for r in test], dtype=float)
        base = np.full(len(test), m.base_rate)
        rate = family_rates(train, m.base_rate)
        fam = np.array([rate.get(r["family"], m.base_rate) for r in test])
        folds.append(
            {
                by: gval,
                "n": len(test),
                "failures": int(len(y) - y.sum()),
                "brier": round(brier(p, y), 5),
                "brier_base_rate": round(brier(base, y), 5),
                "brier_family_rate": round(brier(fam, y), 5),
            }
        )
        preds += [
            (r, float(pi), m.base_rate, float(fi)) for r, pi, fi in zip(test, p, fam, strict=True)
        ]
    return {"by": by, "folds": folds, **_scores(preds), "predictions": preds}


def scored(
    m: SuccessModel, train: Sequence[dict[str, Any]], test: Sequence[dict[str, Any]]
) -> dict[str, Any]:
    """The model (fitted on `train`) on a test set it was not fitted on: its Brier score
    against the training base rate's and family rates', overall and per family."""
    p = predict(m, test)
    rate = family_rates(train, m.base_rate)
    preds = [
        (r, float(pi), m.base_rate, float(rate.get(r["family"], m.base_rate)))
        for r, pi in zip(test, p, strict=True)
    ]
    return {**_scores(preds), "predictions": preds}


def family_rates(rows: Sequence[dict[str, Any]], default: float) -> dict[str, float]:
    """Each family's success share in `rows` (the per-family table without features)."""
    out = {}
    for fam in FAMILIES:
        ys = [r["success"] for r in rows if r["family"] == fam]
        out[fam] = sum(ys) / len(ys) if ys else default
    return out


Pred = tuple[dict[str, Any], float, float, float]  # row, p, base rate, family rate


def _scores(preds: Sequence[Pred]) -> dict[str, Any]:
    def sc(sel: list[Pred]) -> dict[str, Any]:
        y = np.array([t[0]["success"] for t in sel], dtype=float)
        p, b, f = (np.array([t[i] for t in sel]) for i in (1, 2, 3))
        return {
            "n": len(sel),
            "failures": int(len(y) - y.sum()),
            "brier": round(brier(p, y), 5),
            "brier_base_rate": round(brier(b, y), 5),
            "brier_family_rate": round(brier(f, y), 5),
            "auc": auc(p, y),
        }

    out = {"all": sc(list(preds))}
    for fam in FAMILIES:
        sel = [t for t in preds if t[0]["family"] == fam]
        if sel:
            out[fam] = sc(sel)
    return {"scores": out}


def reliability_png(preds: Sequence[Pred], path: Any, title: str, bins: int = 10) -> None:
    """The reliability diagram of held-out predictions, all families and per family, on the
    failure side (failures are rare, p near 1): the observed failure share against the
    predicted 1 - p per bin of equal counts (deciles of the prediction; marker area ~
    samples; a 95 % Wilson interval per bin), the diagonal, and the base rate's single point
    (the Brier scores and AUC in the titles)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vftwin.campaign.stats import wilson_interval

    fams = ["all", *[f for f in FAMILIES if any(t[0]["family"] == f for t in preds)]]
    fig, axes = plt.subplots(1, len(fams), figsize=(3.2 * len(fams), 3.5), squeeze=False)
    for ax, fam in zip(axes[0], fams, strict=True):
        sel = [t for t in preds if fam == "all" or t[0]["family"] == fam]
        y = np.array([t[0]["success"] for t in sel], dtype=float)
        p, b, fr = (np.array([t[i] for t in sel]) for i in (1, 2, 3))
        q = 1.0 - p
        order = np.argsort(q, kind="stable")
        xs, ys, ns, lo, hi = [], [], [], [], []
        for part in np.array_split(order, min(bins, len(order))):
            if not len(part):
                continue
            k, n = int(len(part) - y[part].sum()), len(part)
            a, c = wilson_interval(k, n)
            xs.append(float(q[part].mean()))
            ys.append(k / n)
            ns.append(n)
            lo.append(k / n - a)
            hi.append(c - k / n)
        top = max([*xs, *ys, 1e-3]) * 1.15
        ax.plot([0, top], [0, top], color="0.6", lw=1, ls="--")
        ax.errorbar(xs, ys, yerr=[lo, hi], fmt="none", ecolor="C0", alpha=0.35, lw=1)
        ax.scatter(
            xs,
            ys,
            s=[12 + 2 * math.sqrt(n) for n in ns],
            color="C0",
            label="model (deciles)",
            zorder=3,
        )
        ax.plot(xs, ys, color="C0", lw=1)
        ax.scatter(
            [float(1.0 - b.mean())],
            [float(1.0 - y.mean())],
            marker="x",
            s=60,
            color="C3",
            label="base rate",
            zorder=4,
        )
        a_u = auc(p, y)
        ax.set_title(
            f"{fam}: n {len(y)}, {int(len(y) - y.sum())} failed\nBrier {brier(p, y):.4f}"
            f" (base {brier(b, y):.4f}, family {brier(fr, y):.4f})"
            f"\nAUC {'-' if a_u is None else f'{a_u:.3f}'}",
            fontsize=7,
        )
        ax.set_xlim(0, top)
        ax.set_ylim(0, max(top, max(ys) + max(hi) if ys else top))
        ax.set_xlabel("predicted 1 - p (failure)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0][0].set_ylabel("observed failure share", fontsize=8)
    axes[0][0].legend(fontsize=7, loc="upper left")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
