"""The likelihood of totals that say the robot ran whole plans: mixed over which plans ran."""

from __future__ import annotations

import math

import pytest
from pydantic import ValidationError

from vftwin.robot.likelihood import drop_loglik, plan_sets, predictive_interval
from vftwin.schemas.robot import RobotTotals


def robot(trials: int, dropped: int, plan_trials: int | None) -> dict:
    return {
        "trials": trials,
        "dropped": dropped,
        "aborted": 0,
        "by_task": {},
        "plan_trials": plan_trials,
    }


# four plans: two the twin always drops, two it never drops (8 trials each)
TWIN = {
    "plans": {f"o/{i}": {"trials": 8, "dropped": 8 if i in (1, 3) else 0} for i in (1, 2, 3, 4)}
}


def test_plan_sets_are_the_choices_of_trials_over_plan_trials_plans() -> None:
    assert plan_sets(robot(10, 1, 5), 4) == [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    assert plan_sets(robot(10, 1, None), 4) is None  # not said: a plan per trial
    assert plan_sets(robot(15, 1, 5), 2) is None  # three plans of two: the numbers do not fit
    assert plan_sets({**robot(10, 1, 5), "aborted": 1}, 4) is None


def test_plans_that_always_drop_need_not_have_been_run() -> None:
    # per trial, half the robot's trials would drop: 1 of 10 is unlikely; as two of the four
    # plans, five trials each, one choice in six leaves both dropping plans out
    per_trial = drop_loglik(robot(10, 1, None), TWIN)
    whole = drop_loglik(robot(10, 1, 5), TWIN)
    assert whole > per_trial + 1.0
    assert predictive_interval(TWIN, 10, robot=robot(10, 1, 5))[0] == 0
    assert predictive_interval(TWIN, 10)[0] >= 1  # each trial's plan drawn alone
    # five drops in ten: one dropping plan run, its five trials all dropped
    assert math.exp(drop_loglik(robot(10, 5, 5), TWIN)) > 0.3


def test_totals_must_be_whole_plans_of_plan_trials() -> None:
    doc = {
        "schema": "vftwin-robot-trials/1",
        "kind": "totals",
        "object": "o",
        "trials": 12,
        "dropped": 1,
        "plan_trials": 5,
    }
    with pytest.raises(ValidationError, match="whole number of plans"):
        RobotTotals.model_validate(doc)
    assert RobotTotals.model_validate({**doc, "trials": 10}).plan_trials == 5
