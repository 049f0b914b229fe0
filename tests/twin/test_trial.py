from __future__ import annotations

import json

import pytest

from tests.twin.handplans import make_plan
from vftwin.errors import InputError
from vftwin.twin.trial import run_trial

KEYS = {"dropped", "final", "sim_time_s", "wall_time_s", "steps"}
STEP_KEYS = {"primitive", "face_match", "centroid_error_mm", "rotation_error_deg", "iou"}


def _without_wall(res: dict) -> str:
    return json.dumps({k: v for k, v in res.items() if k != "wall_time_s"}, sort_keys=True)


def test_same_plan_and_seed_give_identical_json() -> None:
    plan = make_plan("square_prism", "1", ["slide_right_up", "move_up"])
    params = {"finger_noise": 0.002, "arm_noise": 0.0002}
    a = run_trial(plan, arm="floating", seed=3, params=params)
    b = run_trial(plan, arm="floating", seed=3, params=params)
    assert _without_wall(a) == _without_wall(b)
    assert KEYS <= set(a) and {"left", "right"} <= set(a["final"]["overlap"])
    assert STEP_KEYS <= set(a["steps"][0])
    c = run_trial(plan, arm="floating", seed=4, params=params)
    assert _without_wall(a) != _without_wall(c)


def test_bad_input_is_an_input_error() -> None:
    plan = make_plan("square_prism", "1", [])
    with pytest.raises(InputError):
        run_trial(plan, arm="ur5")
    with pytest.raises(InputError):
        run_trial(plan, arm="floating", params={"gravity": 1})
    with pytest.raises(InputError):
        run_trial({"schema": "nope"})
