"""A finished study read as a fit: the fitted values with 95 % intervals, per object the
prediction beside the robot (fitted, base profile, leave one object out), the profile file.

Interval of a parameter: the range of its values over the study's trials whose
log-likelihood is within CHI2_95 / 2 (1.92) of the best (a profile-likelihood interval as
far as the trials sampled it), widened on each side to the nearest trial outside that set
(the crossing lies between the two) or to the range's end when no trial lies beyond
(reaching a range bound means "not bounded by the data, or not sampled there"). The twin's own
sampling error (few trials per plan) is inside each trial's likelihood, not removed from it.

Leave one object out, selected (`leave_one_out`; calibrate.refit_leave_one_out refits
instead, a study per object without it): for each object, the trial that best explains the
other objects
(their drops and overlaps; no new twin runs: every trial stored every object's twin results),
and its prediction of the left-out object's drop count with a 95 % predictive interval
(likelihood.predictive_interval). The study's proposals were guided by all objects, so the
held-out object is not wholly unseen: the selection is, the candidates are not.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vftwin.robot.likelihood import loglik, object_rate, pooled_overlap, predictive_interval
from vftwin.robot.params import CAL_PARAMS, apply

CHI2_95_HALF = 1.920729410347062  # chi2(1) 95 % quantile / 2


def fitted_values(hist: list[dict[str, Any]], params: list[str]) -> dict[str, Any]:
    best = max(hist, key=lambda h: h["loglik"])
    near = [h for h in hist if h["loglik"] >= best["loglik"] - CHI2_95_HALF]
    out: dict[str, Any] = {}
    far = [h for h in hist if h["loglik"] < best["loglik"] - CHI2_95_HALF]
    for p in params:
        cp = CAL_PARAMS[p]
        vals = [h["values"][p] for h in near]
        lo, hi = min(vals), max(vals)
        # the crossing lies between the last trial inside and the first outside: the bound
        # is the nearest trial outside (conservative), the range's end if none
        below = [h["values"][p] for h in far if h["values"][p] < lo]
        above = [h["values"][p] for h in far if h["values"][p] > hi]
        lo = max(below) if below else cp.low
        hi = min(above) if above else cp.high
        out[p] = {"value": best["values"][p], "ci95": [lo, hi], "unit": cp.unit,
                  "range": [cp.low, cp.high], "meaning": cp.meaning,
                  "at_bound": bool(np.isclose(lo, cp.low) or np.isclose(hi, cp.high)),
                  "trials_in_interval": len(near)}
    return out


def prediction(robot: dict[str, Any], twin: dict[str, Any], seed: int) -> dict[str, Any]:
    lo, hi = predictive_interval(twin, robot["trials"], seed=seed, robot=robot)
    plans = list(twin["plans"].values())
    return {"rate": float(np.mean([p["dropped"] / p["trials"] for p in plans])),
            "rate_jeffreys": object_rate(twin), "pi95": [lo, hi],
            "inside": bool(lo <= robot["dropped"] <= hi),
            "overlap": twin["overlap_mean"],
            "twin_trials": sum(p["trials"] for p in twin["plans"].values()),
            "twin_dropped": sum(p["dropped"] for p in twin["plans"].values())}


def per_object(robot: dict[str, dict[str, Any]], h: dict[str, Any]) -> dict[str, Any]:
    return {o: prediction(robot[o], h["twin"][o], i) for i, o in enumerate(robot)}


def leave_one_out(robot: dict[str, dict[str, Any]], hist: list[dict[str, Any]]
                  ) -> dict[str, Any]:
    objs = list(robot)
    out: dict[str, Any] = {}
    for i, o in enumerate(objs):
        rest = [x for x in objs if x != o]
        if not rest:
            break
        best = max(hist, key=lambda h: loglik(robot, h["twin"], rest)["total"])
        out[o] = {"trial": best["number"], "values": best["values"],
                  **prediction(robot[o], best["twin"][o], 1000 + i)}
    return out


def summary(robot: dict[str, dict[str, Any]], hist: list[dict[str, Any]], params: list[str],
            base_profile: dict[str, Any] | None) -> dict[str, Any]:
    best = max(hist, key=lambda h: h["loglik"])
    base = next((h for h in hist if h["base"]), None)
    objs = list(robot)
    loo = leave_one_out(robot, hist)
    fit = fitted_values(hist, params)
    profile = apply((base_profile or {}).get("params", {}),
                    {p: v["value"] for p, v in fit.items()})
    walls = [o["wall_per_trial_s"] for h in hist for o in h["twin"].values()
             if o.get("wall_per_trial_s") is not None]
    twin_trials = sum(sum(p["trials"] for p in o["plans"].values()) for h in hist
                      for o in h["twin"].values())
    return {
        "params": fit,
        "best_trial": best["number"], "best_loglik": best["loglik"],
        "base_trial": base["number"] if base else None,
        "base_loglik": base["loglik"] if base else None,
        "robot": {o: {"trials": robot[o]["trials"], "dropped": robot[o]["dropped"],
                      "overlap_mean": robot[o]["overlap_mean"],
                      "overlap_of": robot[o]["overlap_of"]} for o in objs},
        "fitted": per_object(robot, best),
        "default": per_object(robot, base) if base else None,
        "loo": loo,
        "loo_inside": sum(v["inside"] for v in loo.values()),
        "pooled_overlap": {
            "fitted": pooled_overlap(robot, best["twin"], objs),
            "default": pooled_overlap(robot, base["twin"], objs) if base else None,
            "loo": _loo_pooled(robot, hist, loo)},
        "profile_params": profile,
        "trials": len(hist),
        "twin_trials": twin_trials,
        "wall_per_twin_trial_s": float(np.mean(walls)) if walls else None,
        "wall_per_study_trial_s": float(np.mean([h["wall_s"] for h in hist if h["wall_s"]]))
        if any(h["wall_s"] for h in hist) else None,
    }


def _loo_pooled(robot: dict[str, Any], hist: list[dict[str, Any]], loo: dict[str, Any]
                ) -> float | None:
    """Mean overlap of held trials over the objects, each from its leave-one-out trial."""
    by_num = {h["number"]: h for h in hist}
    pairs = [(max(robot[o]["trials"] - robot[o]["dropped"], 0),
              by_num[v["trial"]]["twin"][o]["overlap_mean"]) for o, v in loo.items()]
    pairs = [p for p in pairs if p[1] is not None]
    if not pairs:
        return None
    w = np.array([p[0] for p in pairs], dtype=float)
    w = np.ones_like(w) if w.sum() <= 0 else w
    return float(np.dot(w / w.sum(), [p[1] for p in pairs]))
