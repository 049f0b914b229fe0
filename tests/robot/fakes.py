"""A fake twin for the calibration tests ONLY: drops and overlaps from the drawn parameters by
a fixed formula (deterministic in seed and parameters), so a synthetic robot with hidden
parameter values has a known answer. Not physics: the real twin drops by contact forces."""

from __future__ import annotations

import hashlib
import math
import os
import time
from typing import Any

from tests.hand_spec import HAND_SPEC  # a whole hand file: the twin's values come from a Hand

SLEEP_ENV = "VFTWIN_FAKE_CAL_SLEEP"  # seconds each fake trial sleeps (to kill a run mid-way)


def _uniform(seed: int, tag: str) -> float:
    h = hashlib.sha256(f"{seed}:{tag}".encode()).digest()
    return int.from_bytes(h[:8], "big") / 2**64


def fake_trial(payload: dict[str, Any]) -> dict[str, Any]:
    plan, seed, params = payload["plan"], payload["seed"], payload["params"]
    time.sleep(float(os.environ.get(SLEEP_ENV, "0")))
    steps = len(plan.get("steps") or [])
    # a drop grows with the finger tracking error and the plan's length
    p_drop = 1.0 - math.exp(-params["finger_noise"] * steps * 6.0)
    dropped = _uniform(seed, "drop") < p_drop
    # the overlap falls with the arm tracking error
    ov = max(0.0, min(1.0, 0.95 - 150.0 * params["arm_noise"] + 0.04 * (_uniform(seed, "ov")
                                                                        - 0.5)))
    return {"dropped": dropped, "final": {"overlap": {"left": ov, "right": ov}},
            "wall_time_s": 0.001}


def fake_plan(task: str, steps: int) -> dict[str, Any]:
    return {"schema": "vftwin-plan/1", "task": task, "object": task.split("/")[0],
            "status": "solved", "steps": [{"index": i} for i in range(steps)],
            "object_spec": {"friction": 1.0}, "hand_spec": HAND_SPEC}
