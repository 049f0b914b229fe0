"""The trial-result and measured-state schemas describe what the twin writes today."""

from __future__ import annotations

import json

import pytest

from tests.twin.handplans import make_plan
from vftwin.schemas import CampaignTrial, MeasuredState, TrialResult, parse


@pytest.fixture(scope="module")
def result() -> dict:
    from vftwin.twin.plan_check import check_plan
    from vftwin.twin.trial import run_trial

    plan = make_plan("square_prism", "1", ["slide_right_up", "move_up"])
    return json.loads(json.dumps(run_trial(check_plan(plan), arm="floating", seed=1)))


def test_a_trial_result_validates(result: dict) -> None:
    rec = parse(TrialResult, result, "trial")
    assert rec.executed_steps == len(rec.steps) == 2
    assert rec.model_dump(mode="json", by_alias=True, exclude_unset=True) == result
    m = rec.steps[-1].measured
    assert m is not None and m.fingers.left.face == "4"
    assert len(m.object_in_hand.R) == 3


def test_measured_states_validate_alone(result: dict) -> None:
    for step in [result["start"], *result["steps"]]:
        parse(MeasuredState, step["measured"], "measured")
    bad = json.loads(json.dumps(result["steps"][0]["measured"]))
    bad["fingers"]["left"]["normal_force"] = -1.0
    with pytest.raises(Exception, match="fingers.left.normal_force: expected a finite number "
                                        "of newtons >= 0"):
        parse(MeasuredState, bad, "measured")


def test_a_campaign_trial_record_validates(result: dict) -> None:
    from vftwin.campaign.pool import JobResult
    from vftwin.campaign.runner import trial_record

    rec = trial_record("square_prism/1", 0, 7, {"mass_scale": 1.0}, False,
                       JobResult("j", ok=True, value=result), "default")
    parse(CampaignTrial, {"schema": "vftwin-campaign-trial/1", **rec}, "trials.jsonl")
