"""Campaign statistics: the paper's Table I per task, per object and overall, plus what it lacks.

Failure = the object was dropped (the paper's definition). A trial whose worker crashed
is an *error*: its outcome is unknown, so it counts in neither the failure rate nor the
overlaps. Overlaps are over the trials that did not drop the object, like the paper's figure.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

Z95 = 1.959963984540054
TRUST_MIN_OVERLAP = 0.5  # overlap of each finger that every trial of a trusted plan reaches
AVOID_FAILURE_RATE = 0.5
# "trust" needs the failure rate's Wilson 95 % upper bound below this (a fraction; the user
# sets it with `vftwin validate --trust-max-failure`). With no drop the bound is
# 3.84 / (n + 3.84): 0.79 for one trial, 0.43 for 5, 0.30 for 9, 0.16 for 20, so 9 drop-free
# trials are the fewest that give "trust" at 0.3, and one trial never does.
TRUST_MAX_FAILURE = 0.3
AVOID_MEAN_OVERLAP = 0.25  # a finger whose contact ends mostly outside its goal
RUNNABLE = ("solved", "partial")  # plan statuses whose steps are executed


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k/n (95 % by default)."""
    if n <= 0:
        return 0.0, 1.0
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return lo, hi


def mean_std(xs: Sequence[float]) -> dict[str, Any]:
    """Mean and sample standard deviation (0 for one value); None for no value."""
    n = len(xs)
    if n == 0:
        return {"mean": None, "std": None, "min": None, "n": 0}
    m = sum(xs) / n
    var = sum((x - m) ** 2 for x in xs) / (n - 1) if n > 1 else 0.0
    return {"mean": m, "std": math.sqrt(var), "min": min(xs), "n": n}


def _mean(xs: Iterable[float | None]) -> float | None:
    vals = [float(x) for x in xs if x is not None]
    return sum(vals) / len(vals) if vals else None


def group_stats(plans: Sequence[dict[str, Any] | None], records: Sequence[dict]) -> dict:
    """Table I columns for a group of tasks (their plans, their trial records)."""
    ok = [r for r in records if r.get("status") == "ok"]
    errors = [r for r in records if r.get("status") != "ok"]
    dropped = [r for r in ok if r.get("dropped")]
    held = [r for r in ok if not r.get("dropped")]
    n = len(ok)
    lo, hi = wilson_interval(len(dropped), n)
    real_plans = [p for p in plans if p is not None]
    return {
        "tasks": len(plans),
        "planned": sum(p.get("status") in RUNNABLE for p in real_plans),
        "planning_time_s": _mean((p.get("stats") or {}).get("time_s") for p in real_plans),
        "trials": len(records),
        "completed": n,
        "errors": len(errors),
        "failures": len(dropped),
        "failure_rate": len(dropped) / n if n else None,
        "failure_ci95": [lo, hi] if n else None,
        "execution_time_s": _mean(r.get("sim_time_s") for r in ok),
        "wall_time_per_trial_s": _mean(r.get("wall_time_s") for r in ok),
        "overlap": {
            side: mean_std([float(r["overlap"][side]) for r in held]) for side in ("left", "right")
        },
        "predicted_overlap": {
            side: _mean(
                ((p.get("totals") or {}).get("overlap") or {}).get(side)
                for p in real_plans
                if p.get("status") in RUNNABLE
            )
            for side in ("left", "right")
        },
    }


def verdict(
    s: dict[str, Any], plan: dict[str, Any] | None, trust_max_failure: float = TRUST_MAX_FAILURE
) -> str:
    """trust | check | avoid | no plan | untested, for one task's statistics.

    trust: no drop, no error, every trial's overlap at least TRUST_MIN_OVERLAP per finger, and
    the failure rate's 95 % Wilson upper bound below `trust_max_failure` (enough trials)."""
    if plan is None or plan.get("status") not in RUNNABLE:
        return "no plan"
    if s["completed"] == 0:
        return "untested"
    means = [s["overlap"][side]["mean"] for side in ("left", "right")]
    if s["failure_rate"] >= AVOID_FAILURE_RATE or any(
        m is not None and m < AVOID_MEAN_OVERLAP for m in means
    ):
        return "avoid"
    lows = [s["overlap"][side]["min"] for side in ("left", "right")]
    if (
        s["failures"] == 0
        and s["errors"] == 0
        and all(m is not None and m >= TRUST_MIN_OVERLAP for m in lows)
        and s["failure_ci95"][1] < trust_max_failure
    ):
        return "trust"
    return "check"


def verdict_basis(s: dict[str, Any], v: str, trust_max_failure: float = TRUST_MAX_FAILURE) -> str:
    """The verdict with the confidence it has: the failure count, its 95 % interval and, for
    a task that is not "trust" only for want of trials, how far the bound is from trust."""
    if not s.get("failure_ci95"):
        return v
    lo, hi = s["failure_ci95"]
    text = (
        f"{v}: {s['failures']}/{s['completed']} dropped, failure rate 95 % CI "
        f"{100 * lo:.0f}-{100 * hi:.0f} %"
    )
    if v == "trust":
        return text + f" (upper bound below {100 * trust_max_failure:.0f} %)"
    if v == "check" and s["failures"] == 0 and s["errors"] == 0 and hi >= trust_max_failure:
        return text + (
            f" (trust needs the upper bound below {100 * trust_max_failure:.0f} %: more trials)"
        )
    return text


def trials_for_trust(trust_max_failure: float = TRUST_MAX_FAILURE, limit: int = 100_000) -> int:
    """The fewest drop-free trials whose failure-rate upper bound is below the threshold."""
    n = 1
    while wilson_interval(0, n)[1] >= trust_max_failure and n < limit:
        n += 1
    return n


def check_trust_max_failure(value: float, what: str = "trust_max_failure") -> float:
    """The trust threshold is a fraction in (0, 1]; anything else is a ValueError."""
    v = float(value)
    if not math.isfinite(v) or not 0.0 < v <= 1.0:
        raise ValueError(f"{what} must be a fraction in (0, 1], got {value!r}")
    return v


def predicted_success(plan: dict[str, Any] | None) -> dict[str, Any]:
    """The plan's predicted success by the success model installed now (vftwin/risk:
    `reannotate_plan`, as the closed loop reads a plan), not the value its file kept from the
    model it was planned with; `predicted_success_from` says which it is: "installed model",
    or "plan file" (no model for the hand, no steps, or a task that cannot be rebuilt)."""
    from vftwin.errors import InputError, NotFoundError
    from vftwin.risk.cost import reannotate_plan

    def value(doc: dict[str, Any]) -> Any:
        return (doc.get("totals") or {}).get("predicted_success")

    if plan is None or plan.get("status") not in RUNNABLE:
        return {
            "predicted_success": None if plan is None else value(plan),
            "predicted_success_from": "plan file",
            "planned_success": None,
        }
    try:
        now = reannotate_plan(plan)
    except (InputError, NotFoundError):
        now = plan
    return {
        "predicted_success": value(now),
        "predicted_success_from": "plan file" if now is plan else "installed model",
        "planned_success": value(plan),
    }


def summarise(
    settings: dict[str, Any],
    plans: dict[str, dict | None],
    records: Sequence[dict],
    trust_max_failure: float = TRUST_MAX_FAILURE,
) -> dict[str, Any]:
    """The campaign summary: per task, per object, all objects (JSON-ready)."""
    check_trust_max_failure(trust_max_failure)
    tasks = list(settings["tasks"])
    by_task: dict[str, list[dict]] = {t: [] for t in tasks}
    for r in records:
        by_task.setdefault(r["task"], []).append(r)
    for rs in by_task.values():
        rs.sort(key=lambda r: r["trial"])

    task_rows = []
    for t in tasks:
        plan = plans.get(t)
        s = group_stats([plan], by_task[t])
        s.pop("tasks")
        s.pop("planned")
        task_rows.append(
            {
                "task": t,
                "object": t.split("/", 1)[0],
                "plan_status": plan.get("status") if plan else "not planned",
                "plan_error": (plan or {}).get("error"),
                "plan_steps": len(plan.get("steps", [])) if plan else None,
                "plan_cost": ((plan or {}).get("totals") or {}).get("cost"),
                # the success model's chance that the plan holds the object (vftwin/risk),
                # beside the share of trials held (1 - failure rate): predicted and measured
                **predicted_success(plan),
                **s,
                "verdict": (v := verdict(s, plan, trust_max_failure)),
                "verdict_basis": verdict_basis(s, v, trust_max_failure),
                "dropped_seeds": [r["seed"] for r in by_task[t] if r.get("dropped")],
                "error_messages": sorted({r["error"] for r in by_task[t] if r.get("error")}),
            }
        )

    objects = sorted({t.split("/", 1)[0] for t in tasks})
    object_rows = []
    for o in objects:
        ts = [t for t in tasks if t.split("/", 1)[0] == o]
        object_rows.append(
            {"object": o, **group_stats([plans.get(t) for t in ts], _cat(by_task, ts))}
        )
    overall = group_stats([plans.get(t) for t in tasks], _cat(by_task, tasks))
    return {
        "tasks": task_rows,
        "objects": object_rows,
        "all": overall,
        "verdict_rule": {
            "trust_max_failure": trust_max_failure,
            "trust_min_overlap": TRUST_MIN_OVERLAP,
            "avoid_failure_rate": AVOID_FAILURE_RATE,
            "avoid_mean_overlap": AVOID_MEAN_OVERLAP,
        },
    }


def _cat(by_task: dict[str, list[dict]], tasks: Iterable[str]) -> list[dict]:
    return [r for t in tasks for r in by_task.get(t, [])]
