"""Test doubles of the planner and the twin for the design machinery tests ONLY.

The fake planner follows the hand it is given: a task is solved when the hand file's palm is
at least PALM_MIN wide (cost 1000 x palm width), else infeasible naming the palm; tasks
ending in /infeasible never are, and /nostart ones are refused at the start. The fake twin
is tests/campaign/fakes.py's. Every call is logged (one line, appended) to the file named by
LOG_ENV, so tests count what ran.
"""

from __future__ import annotations

import json
import os
from typing import Any

from tests.campaign import fakes as campaign_fakes

LOG_ENV = "VFTWIN_DESIGN_FAKE_LOG"
PALM_MIN = 0.05  # m


def _log(line: str) -> None:
    path = os.environ.get(LOG_ENV)
    if path:
        with open(path, "a") as fh:
            fh.write(line + "\n")


def fake_plan(payload: dict[str, Any]) -> dict[str, Any]:
    with open(payload["planner"]["hand"]) as fh:
        hand = json.load(fh)
    _log(f"plan {hand['palm_width']:g} {payload['task']}")
    if payload["task"].endswith("/nostart"):
        from vftwin.errors import InfeasibleError

        raise InfeasibleError(f"{payload['task']}: start grasp: the fake hand cannot hold it")
    doc = campaign_fakes.fake_plan(payload)
    doc["hand_spec"] = hand
    if doc["status"] == "solved" and hand["palm_width"] < PALM_MIN:
        doc |= {"status": "infeasible", "steps": [], "message": "palm too narrow (fake)"}
    doc["totals"] = {**doc["totals"], "cost": round(1000 * hand["palm_width"], 6)}
    return doc


def fake_trial(payload: dict[str, Any]) -> dict[str, Any]:
    _log(f"trial {payload['plan']['hand_spec']['palm_width']:g} {payload['plan']['task']} "
         f"{payload['seed']}")
    return campaign_fakes.fake_trial(payload)


FAKES = {"plan_job": fake_plan, "trial_job": fake_trial}
