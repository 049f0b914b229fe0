"""Success-model rows from validation campaigns (`vftwin validate --out DIR`): one row per
plan step a trial reached, its features computed from the planner's problem of the plan's
task and the step's planned states (the ones the risk cost sees in the search), labelled
held (1) or dropped at this step (0).

Only open-loop campaigns: a trial's step i is its plan's step i there (closed loop executes
the controller's re-plans, whose states the campaign does not keep). Steps after a drop
are not rows (they were not executed); trials that errored are left out.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from vftwin.errors import InputError


def campaign_rows(
    folder: Path | str, progress: Callable[[str], None] | None = None
) -> list[dict[str, Any]]:
    """The rows of one open-loop campaign folder (schema vftwin-campaign/1)."""
    from vftwin.campaign.store import CampaignStore

    store = CampaignStore(Path(folder))
    settings = store.read_settings()
    if settings is None:
        raise InputError(f"{folder}: not a campaign folder (no campaign.json)")
    if settings.get("loop") == "closed":
        raise InputError(
            f"{folder}: a closed-loop campaign; success rows need open-loop "
            "trials (a trial's step i is its plan's step i)"
        )
    seed = int(settings.get("seed") or 0)
    recs = [r for r in store.records() if not r.get("error") and r.get("status") == "ok"]
    out: list[dict[str, Any]] = []
    for task in sorted({r["task"] for r in recs}):
        plan = store.load_plan(task)
        if not plan or plan.get("status") != "solved" or not plan.get("steps"):
            continue
        if progress:
            progress(f"features of {task} (campaign seed {seed})")
        steps = plan_step_features(task, plan)
        for r in (r for r in recs if r["task"] == task):
            failed = first_failure(r, len(steps))
            if failed == -1:
                continue  # dropped before its first step (the set-up): no step to blame
            last = len(steps) - 1 if failed is None else failed[0]  # type: ignore[index]
            for i in range(last + 1):
                fam, prim, feats = steps[i]
                kind = failed[1] if failed is not None and i == last else "held"  # type: ignore[index]
                held = int(kind == "held")
                out.append(
                    {
                        "source": "campaign",
                        "seed": seed,
                        "object": r["object"],
                        "task": task,
                        "trial": int(r["trial"]),
                        "step": i,
                        "family": fam,
                        "primitive": prim,
                        "held": held,
                        "kind": kind,
                        "features": feats,
                        "hand": plan.get("hand") or "reference",
                        "planner_model": plan.get("model") or "physics",
                    }
                )
    return out


def first_failure(rec: dict[str, Any], n_steps: int) -> tuple[int, str] | int | None:
    """(step, "drop" or "faces") of a trial record's first failed plan step, None when every
    step held, -1 when it dropped before its first step (in the set-up)."""
    drop = rec.get("drop_step") if rec.get("dropped") else None
    if drop is not None and int(drop) < 0:
        return -1
    for st in rec.get("steps") or []:
        i = int(st.get("index", -1))
        if drop is not None and i == int(drop):
            return i, "drop"
        if 0 <= i < n_steps and st.get("face_match") is False:
            return i, "faces"
    if drop is not None and 0 <= int(drop) < n_steps:
        return int(drop), "drop"
    return None


def aggregate(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Campaign rows summed per campaign seed, task and plan step (the step's features are
    the same in every trial of a plan): `n` trials reached the step, `drops` of them failed
    there (dropped the object or left it on other faces). What the dataset file holds
    (vftwin/data/success/)."""
    acc: dict[tuple[int, str, int], dict[str, Any]] = {}
    for r in rows:
        k = (int(r["seed"]), str(r["task"]), int(r["step"]))
        a = acc.get(k)
        if a is None:
            a = acc[k] = {
                key: r[key]
                for key in (
                    "source",
                    "seed",
                    "object",
                    "task",
                    "step",
                    "family",
                    "primitive",
                    "features",
                    "hand",
                    "planner_model",
                )
            } | {"n": 0, "drops": 0}
        a["n"] += 1
        a["drops"] += 1 - int(r["held"])
    return [acc[k] for k in sorted(acc)]


def plan_step_features(task: str, plan: dict[str, Any]) -> list[tuple[str, str, dict[str, float]]]:
    """(family, primitive, features) of each step of a plan file of `task`."""
    from vftwin.planner.api import make_problem
    from vftwin.risk.cost import plan_states
    from vftwin.risk.features import step_features
    from vftwin.twin.plan_check import check_plan

    p = make_problem(
        task, hand=plan.get("hand") or "reference", model=plan.get("model") or "physics"
    )
    rec = check_plan(plan)
    prims = {q.name: q for q in p.primitives}
    out = []
    for step, (before, after) in zip(rec.steps, plan_states(p, rec), strict=True):
        prim = prims[step.primitive]
        feats = {k: round(v, 6) for k, v in step_features(p, before, after).items()}
        out.append((prim.family, prim.name, feats))
    return out
