"""A calibration's files: DIR/profile.json (a noise profile `--noise FILE` takes), DIR/fit.json,
DIR/report.md and DIR/calibration.png (predicted against robot failure rate per object);
DIR/report.html is the viewer's (vftwin/view/calibration.py, written by `vftwin calibrate`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vftwin.robot.likelihood import OVERLAP_SIGMA
from vftwin.storage import atomic_write_json, atomic_write_text

FILES = {"profile": "profile.json", "fit": "fit.json", "report": "report.md",
         "plot": "calibration.png", "study": "study.db"}


def profile_document(fit: dict[str, Any], name: str, base_name: str) -> dict[str, Any]:
    vals = ", ".join(f"{p} {v['value']:.4g} {v['unit']} (95 % {v['ci95'][0]:.3g}-"
                     f"{v['ci95'][1]:.3g})" for p, v in fit["params"].items())
    return {"schema": "vftwin-noise/1", "name": name,
            "description": f"Calibrated by `vftwin calibrate` from base profile {base_name!r} on "
                           f"robot trials: {vals}; {fit['trials']} study trials.",
            "params": fit["profile_params"]}


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.0f} %"


def _pred_cells(p: dict[str, Any] | None) -> list[str]:
    if p is None:
        return ["–", "–", "–"]
    return [f"{_pct(p['rate'])} ({p['twin_dropped']}/{p['twin_trials']})",
            f"{p['pi95'][0]}–{p['pi95'][1]}" + (" ✓" if p["inside"] else " ✗"),
            _pct(p["overlap"])]


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header),
            *("| " + " | ".join(r) + " |" for r in rows)]


def markdown(fit: dict[str, Any], meta: dict[str, Any]) -> str:
    robot = fit["robot"]
    lines = [
        "# Twin calibration against robot trials", "",
        f"Robot trials: `{meta['records']}`; base profile `{meta['base']}`; parameters "
        f"{', '.join(f'`{p}`' for p in fit['params'])}; {fit['trials']} study trials "
        f"(budget {meta['budget']}) of {meta['trials_per_plan']} twin trial(s) per plan, "
        f"{fit['twin_trials']} twin trials in all; arm `{meta['arm']}`, seed {meta['seed']}.",
        "",
        f"Time: {_s(fit['wall_per_twin_trial_s'])} per twin trial (inside the worker), "
        f"{_s(fit['wall_per_study_trial_s'])} per study trial (one twin campaign, "
        f"{meta['workers']} worker(s)).", "",
        "Likelihood: the robot's drop count per object as a beta-binomial (the twin's rate "
        "of each plan Beta(drops + 0.5, held + 0.5) from its trials, the object's plans mixed "
        "with equal weight: which plan the robot ran is not known from totals) and the mean "
        f"overlap of held trials as a normal (robot figure read ± {100 * OVERLAP_SIGMA:.0f} "
        "points, plus the twin's standard error).", "",
        "## Fitted values", "",
        *_table(["Parameter", "Fitted", "95 % interval", "Range searched", "Meaning"], [
            [p, f"{v['value']:.4g} {v['unit']}", f"{v['ci95'][0]:.4g}–{v['ci95'][1]:.4g}"
             + (" (reaches a bound)" if v["at_bound"] else ""),
             f"{v['range'][0]:g}–{v['range'][1]:g}", v["meaning"]]
            for p, v in fit["params"].items()]),
        "",
        f"Interval: the values of the {next(iter(fit['params'].values()))['trials_in_interval']}"
        " study trial(s) whose log-likelihood is within 1.92 of the best (profile likelihood as "
        "far as the trials sampled it). Best log-likelihood "
        f"{fit['best_loglik']:.2f} (trial {fit['best_trial']})"
        + (f"; the base profile's {fit['base_loglik']:.2f} (trial {fit['base_trial']})."
           if fit["base_loglik"] is not None else "."), "",
        "## Per object: predicted against robot", "",
        "Each cell: the twin's failure rate (mean over the object's plans of drops / twin "
        "trials; the twin's drops and trials in brackets), the 95 % predictive interval of "
        "the robot's drop count in its number of trials (✓ the robot's count inside), and "
        "the twin's mean overlap of held trials. The interval carries the twin's own sampling "
        "error: with few twin trials per plan it is wide, and inside it says little. "
        + _loo_text(fit), "",
        *_table(["Object", "Robot", "Fitted: rate", "PI", "overlap", "Default: rate", "PI",
                 "overlap", "LOO: rate", "PI", "overlap"], [
            [o, f"{r['dropped']}/{r['trials']}, overlap {_pct(r['overlap_mean'])}"
             + (" (all objects)" if r["overlap_of"] == "all" else ""),
             *_pred_cells(fit["fitted"][o]),
             *_pred_cells((fit["default"] or {}).get(o)),
             *_pred_cells(fit["loo"].get(o))]
            for o, r in robot.items()]),
        "",
        f"Leave one object out: the robot's drop count inside the 95 % predictive interval for "
        f"**{fit['loo_inside']} of {len(fit['loo'])}** objects. Mean overlap of held trials "
        f"(weighted by the robot's held trials): fitted {_pct(fit['pooled_overlap']['fitted'])}, "
        f"default {_pct(fit['pooled_overlap']['default'])}, leave-one-out "
        f"{_pct(fit['pooled_overlap']['loo'])}.", *_loo_rows(fit), "",
        f"![predicted against robot failure rate]({FILES['plot']})", "",
        "## Study history", "",
        *_table(["Trial", *fit["params"], "log-likelihood", "s"], [
            [str(h["number"]) + (" (base)" if h["base"] else ""),
             *(f"{h['values'][p]:.4g}" for p in fit["params"]), f"{h['loglik']:.2f}",
             _s(h["wall_s"])] for h in meta["history"]]),
        "",
        f"Files: `{FILES['profile']}` (use it: `vftwin validate ... --noise "
        f"{Path(meta['out']) / FILES['profile']}`), `{FILES['fit']}`, `{FILES['study']}` "
        "(optuna, SQLite; the same command resumes it).", "",
    ]
    return "\n".join(lines)


def _loo_text(fit: dict[str, Any]) -> str:
    if fit.get("loo_refit"):
        budgets = {v["budget"] for v in fit["loo"].values()}
        return ("Leave one object out, refitted: for each object a study of its own "
                f"({', '.join(map(str, sorted(budgets)))} trials, `loo/OBJECT/study.db`) on "
                "the other objects' records only, then twin trials of the held-out object's "
                "plans under that study's best values predict it. The robot's pooled overlap "
                "figure is one number over all objects, so each refit still sees it.")
    return ("Leave one object out, selected (not refitted: `--loo-budget N` refits): the "
            "study trial that best explains the other objects predicts this one; the "
            "proposals were guided by every object.")


def _loo_rows(fit: dict[str, Any]) -> list[str]:
    if not fit.get("loo_refit"):
        return []
    return ["", "Refits without each object: fitted values, study trials, wall time.", "",
            *_table(["Held out", *fit["params"], "log-likelihood (rest)", "wall"], [
                [o, *(f"{v['values'][p]:.4g}" for p in fit["params"]),
                 f"{v['loglik_rest']:.2f}", _s(v["wall_s"])] for o, v in fit["loo"].items()])]


def _s(x: float | None) -> str:
    return "–" if x is None else f"{x:.2f} s"


def calibration_plot(fit: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    objs = list(fit["robot"])
    fig, ax = plt.subplots(figsize=(6, 5))
    for key, marker, label in (("fitted", "o", "fitted"), ("loo", "s", "leave one out"),
                               ("default", "^", "base profile")):
        preds = fit.get(key) or {}
        xs, ys, lo, hi = [], [], [], []
        for o in objs:
            if o not in preds:
                continue
            r, p = fit["robot"][o], preds[o]
            xs.append(r["dropped"] / r["trials"])
            ys.append(p["rate"])
            lo.append(p["rate"] - p["pi95"][0] / r["trials"])
            hi.append(p["pi95"][1] / r["trials"] - p["rate"])
        if xs:
            ax.errorbar(xs, ys, yerr=[[max(v, 0) for v in lo], [max(v, 0) for v in hi]],
                        fmt=marker, capsize=3, label=label, alpha=0.8)
    ax.plot([0, 1], [0, 1], "k--", lw=0.8)
    ax.set_xlabel("robot failure rate")
    ax.set_ylabel("twin failure rate (bars: 95 % predictive interval / trials)")
    ax.set_xlim(-0.02, 0.6)
    ax.set_ylim(-0.02, 1.0)
    ax.legend()
    ax.set_title("Calibration: twin against robot, per object")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name("." + path.name + ".tmp.png")
    fig.savefig(tmp, dpi=100)
    plt.close(fig)
    tmp.replace(path)


def write_outputs(out: Path, fit: dict[str, Any], meta: dict[str, Any]) -> dict[str, str]:
    atomic_write_json(out / FILES["profile"],
                      profile_document(fit, meta["profile_name"], meta["base"]))
    atomic_write_json(out / FILES["fit"], {**fit, "meta": {k: v for k, v in meta.items()
                                                           if k != "history"}})
    calibration_plot(fit, out / FILES["plot"])
    atomic_write_text(out / FILES["report"], markdown(fit, meta))
    return {k: str(out / v) for k, v in FILES.items()}
