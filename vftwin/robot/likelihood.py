"""How likely the robot's outcomes are under a twin campaign: binomial drops, normal overlap.

Per object the twin's drop probability mixes over that object's plans with equal weight (which
plan the robot ran is not known from totals; trial records give it per task). Totals that say
the robot ran each plan it chose `plan_trials` times (the paper: 1-3 plans, 5 trials each) mix
over which plans those were instead: every set of trials / plan_trials plans equally likely,
the count under a set the sum of its plans' beta-binomials (`plan_sets`). The twin's
rate of a plan is known only from its few trials: Beta(drops + 0.5, held + 0.5) (Jeffreys),
and the robot's count is scored by the beta-binomial, the binomial averaged over that
uncertainty (so a plan the twin never dropped in a few trials still has a finite likelihood
of a robot drop, and few twin trials widen the fit rather than sharpen it by chance). The
object's mixed rate is the mean of its plans' rates, as a Beta of the same mean and
variance. The overlap term compares the twin's mean overlap of held
trials with the robot's, as a normal with the robot figure's reading error (OVERLAP_SIGMA)
and the twin's standard error; a pooled figure (overlap_of "all") is compared with the twin's
mean over the same objects weighted by the robot's held trials.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
from scipy import stats

OVERLAP_SIGMA = 0.05  # "around 70 %": read as +- 5 points (one standard deviation)


def plan_rate(drops: int, trials: int) -> float:
    return (drops + 0.5) / (trials + 1.0)


def object_rate(twin: dict[str, Any]) -> float:
    """The twin's drop probability of an object: the mean of its plans' rates."""
    rates = [plan_rate(p["dropped"], p["trials"]) for p in twin["plans"].values()]
    return float(np.mean(rates))


def _beta(p: dict[str, Any]) -> tuple[float, float]:
    return p["dropped"] + 0.5, p["trials"] - p["dropped"] + 0.5


def mixed_beta(plans: list[dict[str, Any]]) -> tuple[float, float]:
    """A Beta with the mean and variance of the mean of the plans' Beta rates."""
    ab = [_beta(p) for p in plans]
    means = [a / (a + b) for a, b in ab]
    var = sum(a * b / ((a + b) ** 2 * (a + b + 1)) for a, b in ab) / len(ab) ** 2
    mu = float(np.mean(means))
    nu = mu * (1 - mu) / var - 1
    return mu * nu, (1 - mu) * nu


MAX_SUBSETS = 2000  # more choices of plans than this: each trial's plan drawn on its own


def plan_sets(robot: dict[str, Any], n_plans: int) -> list[tuple[int, ...]] | None:
    """Which plans the robot may have run, when its totals say it ran each of the plans it
    chose `plan_trials` times (trials / plan_trials of the object's plans, which ones not
    known): every such set of plan indices, equally likely. None when the records do not say
    (or the numbers do not fit): then each trial's plan is drawn on its own."""
    m = robot.get("plan_trials")
    if not m or robot["by_task"] or robot.get("aborted") or robot["trials"] % m:
        return None
    k = robot["trials"] // m
    if not 1 <= k <= n_plans or math.comb(n_plans, k) > MAX_SUBSETS:
        return None
    return list(itertools.combinations(range(n_plans), k))


def _set_pmf(plans: list[dict[str, Any]], chosen: tuple[int, ...], m: int) -> np.ndarray:
    """The pmf of the robot's drop count over m trials of each chosen plan (beta-binomial per
    plan, convolved)."""
    pmf = np.ones(1)
    ks = np.arange(m + 1)
    for j in chosen:
        a, b = _beta(plans[j])
        pmf = np.convolve(pmf, stats.betabinom.pmf(ks, m, a, b))
    return pmf


def drop_loglik(robot: dict[str, Any], twin: dict[str, Any]) -> float:
    if robot["by_task"]:  # trial records: per task, that task's plan
        ll = 0.0
        for task, c in robot["by_task"].items():
            a, b = _beta(twin["plans"][task])
            ll += float(stats.betabinom.logpmf(c["dropped"], c["trials"], a, b))
        return ll
    plans = list(twin["plans"].values())
    sets = plan_sets(robot, len(plans))
    if sets is not None:  # totals of whole plans: mixed over which plans ran
        p = float(np.mean([_set_pmf(plans, s, robot["plan_trials"])[robot["dropped"]]
                           for s in sets]))
        return math.log(max(p, 1e-300))
    a, b = mixed_beta(plans)
    return float(stats.betabinom.logpmf(robot["dropped"], robot["trials"], a, b))


def _normal(x: float, mu: float, sigma: float) -> float:
    return -0.5 * ((x - mu) / sigma) ** 2 - math.log(sigma * math.sqrt(2 * math.pi))


def overlap_terms(robot: dict[str, dict[str, Any]], twin: dict[str, dict[str, Any]],
                  objects: list[str]) -> dict[str, float]:
    """Log-likelihood of the robot's overlaps: per object (overlap_of object) and one "(all)"
    term for the pooled figure, over `objects` only."""
    out: dict[str, float] = {}
    pooled: list[tuple[float, float, float]] = []  # (weight, twin mean, twin se)
    robot_pooled = None
    for o in objects:
        r, t = robot[o], twin[o]
        if r["overlap_mean"] is None or t["overlap_mean"] is None:
            continue
        se = t["overlap_se"]
        if r["overlap_of"] == "all":
            robot_pooled = r["overlap_mean"]
            pooled.append((max(r["trials"] - r["dropped"], 0), t["overlap_mean"], se))
        else:
            out[o] = _normal(r["overlap_mean"], t["overlap_mean"],
                             math.hypot(OVERLAP_SIGMA, se))
    if pooled and robot_pooled is not None:
        w = np.array([p[0] for p in pooled], dtype=float)
        if w.sum() <= 0:
            w = np.ones_like(w)
        w = w / w.sum()
        mu = float(np.dot(w, [p[1] for p in pooled]))
        se = float(np.sqrt(np.dot(w**2, [p[2] ** 2 for p in pooled])))
        out["(all)"] = _normal(robot_pooled, mu, math.hypot(OVERLAP_SIGMA, se))
    return out


def pooled_overlap(robot: dict[str, dict[str, Any]], twin: dict[str, dict[str, Any]],
                   objects: list[str]) -> float | None:
    """The twin's mean overlap over `objects`, weighted by the robot's held trials."""
    pairs = [(max(robot[o]["trials"] - robot[o]["dropped"], 0), twin[o]["overlap_mean"])
             for o in objects if twin[o]["overlap_mean"] is not None]
    if not pairs:
        return None
    w = np.array([p[0] for p in pairs], dtype=float)
    w = np.ones_like(w) if w.sum() <= 0 else w
    return float(np.dot(w / w.sum(), [p[1] for p in pairs]))


def loglik(robot: dict[str, dict[str, Any]], twin: dict[str, dict[str, Any]],
           objects: list[str] | None = None) -> dict[str, Any]:
    """{"total", "drops": {object: ll}, "overlap": {object or "(all)": ll}} over `objects`."""
    objs = list(robot) if objects is None else objects
    drops = {o: drop_loglik(robot[o], twin[o]) for o in objs if robot[o]["trials"] > 0}
    ov = overlap_terms(robot, twin, objs)
    return {"total": sum(drops.values()) + sum(ov.values()), "drops": drops, "overlap": ov}


def predictive_interval(twin: dict[str, Any], n: int, level: float = 0.95,
                        draws: int = 20000, seed: int = 0,
                        robot: dict[str, Any] | None = None) -> tuple[int, int]:
    """The 95 % predictive interval of a robot's drop count in n trials of an object: each
    plan's rate drawn from its Beta(drops + 0.5, held + 0.5) (the twin's own sampling error),
    a plan drawn per robot trial (or, when `robot`'s totals say it ran whole plans
    `plan_trials` times each, a set of plans drawn per draw: plan_sets), the count binomial."""
    rng = np.random.default_rng(seed)
    plans = list(twin["plans"].values())
    a = np.array([p["dropped"] + 0.5 for p in plans])
    b = np.array([p["trials"] - p["dropped"] + 0.5 for p in plans])
    rates = rng.beta(a[None, :], b[None, :], size=(draws, len(plans)))
    sets = plan_sets(robot, len(plans)) if robot is not None and robot["trials"] == n else None
    if sets is not None:
        m = int(robot["plan_trials"]) if robot is not None else 1
        chosen = np.array(sets)[rng.integers(0, len(sets), size=draws)]
        pick = np.repeat(chosen, m, axis=1)
    else:
        pick = rng.integers(0, len(plans), size=(draws, n))
    p = np.take_along_axis(rates, pick, axis=1)
    k = (rng.random((draws, n)) < p).sum(axis=1)
    lo, hi = np.quantile(k, [(1 - level) / 2, 1 - (1 - level) / 2])
    return int(math.floor(lo)), int(math.ceil(hi))
