"""Test doubles of the planner and the twin, for the campaign machinery tests ONLY.

They follow the contracts of vftwin.planner.api.plan and vftwin.twin.trial.run_trial closely
enough for the campaign code and are deterministic in (task, seed, params).
"""

from __future__ import annotations

import os
import signal
import time
from typing import Any

from tests.hand_spec import HAND_SPEC  # a whole hand file: the twin's values come from a Hand

SLOW_ENV = "VFTWIN_FAKE_TRIAL_SLEEP"  # seconds each fake trial sleeps


def fake_plan(payload: dict[str, Any]) -> dict[str, Any]:
    task = payload["task"]
    status = "infeasible" if task.endswith("/infeasible") else "solved"
    return {
        "schema": "vftwin-plan/1",
        "object": task.split("/")[0],
        "task": task,
        "status": status,
        "object_spec": {"friction": 1.0},
        "hand_spec": HAND_SPEC,
        "steps": [] if status == "infeasible" else [{"index": 0, "primitive": "slide_left_up"}],
        "totals": {"overlap": {"left": 1.0, "right": 0.9}},
        "stats": {"time_s": 0.01 * len(task)},
    }


def fake_trial(payload: dict[str, Any]) -> dict[str, Any]:
    plan, seed, params = payload["plan"], payload["seed"], payload["params"]
    if plan["task"].endswith("/segfault"):
        os.kill(os.getpid(), signal.SIGSEGV)
    if plan["task"].endswith("/raise"):
        raise RuntimeError("the twin refused")
    if plan["task"].endswith("/hang"):
        time.sleep(3600)
    time.sleep(float(os.environ.get(SLOW_ENV, "0")))
    mu = 1.0 if params is None else params["pad_mu_low"] * 20
    left = ((seed % 997) / 997.0 + mu) % 1.0
    return {
        "dropped": seed % 5 == 0,
        "final": {"overlap": {"left": left, "right": 1.0 - left / 2}},
        "sim_time_s": 1.0 + (seed % 10) / 10,
        "wall_time_s": 0.01,
        "steps": [
            {
                "primitive": "slide_left_up",
                "face_match": True,
                "centroid_error_mm": seed % 3,
                "rotation_error_deg": 0.5,
                "iou": 0.9,
            }
        ],
        "pid": os.getpid(),
    }
