"""What a worker runs: plan a task, or run one twin trial. Module-level, so picklable.

The planner and the twin are imported inside the job, so the campaign's parent process
never loads PyBullet and a worker loads only what its jobs need.
"""

from __future__ import annotations

import time
from typing import Any


def plan_task(payload: dict[str, Any]) -> dict[str, Any]:
    """payload: task, catalog_dirs, planner (keyword arguments of vftwin.planner.api.plan)."""
    from vftwin.planner.api import plan

    t0 = time.perf_counter()
    rec = plan(payload["task"], catalog_dirs=payload.get("catalog_dirs"), **payload["planner"])
    out = rec.to_json()  # what the campaign stores (and a worker pool carries)
    out["stats"].setdefault("time_s", time.perf_counter() - t0)
    return out


def twin_trial(payload: dict[str, Any]) -> dict[str, Any]:
    """payload: plan (the document the campaign stores, checked here), arm, seed, params
    (None: the twin's nominal world)."""
    from vftwin.twin.plan_check import check_plan
    from vftwin.twin.trial import run_trial

    return run_trial(
        check_plan(payload["plan"]), arm=payload["arm"], seed=payload["seed"],
        params=payload["params"]
    )
