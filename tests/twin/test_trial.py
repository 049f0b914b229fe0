from __future__ import annotations

import dataclasses
import json

import pytest

from tests.twin.handplans import make_plan
from vftwin.errors import InputError
from vftwin.twin.plan_check import check_plan
from vftwin.twin.trial import run_trial

KEYS = {"dropped", "final", "sim_time_s", "wall_time_s", "steps"}
STEP_KEYS = {"primitive", "face_match", "centroid_error_mm", "rotation_error_deg", "iou"}


def _without_wall(res: dict) -> str:
    return json.dumps({k: v for k, v in res.items() if k != "wall_time_s"}, sort_keys=True)


def test_same_plan_and_seed_give_identical_json() -> None:
    plan = check_plan(make_plan("square_prism", "1", ["slide_right_up", "move_up"]))
    params = {"finger_noise": 0.002, "arm_noise": 0.0002}
    a = run_trial(plan, arm="floating", seed=3, params=params)
    b = run_trial(plan, arm="floating", seed=3, params=params)
    assert _without_wall(a) == _without_wall(b)
    assert KEYS <= set(a) and {"left", "right"} <= set(a["final"]["overlap"])
    assert STEP_KEYS <= set(a["steps"][0])
    c = run_trial(plan, arm="floating", seed=4, params=params)
    assert _without_wall(a) != _without_wall(c)


def test_bad_input_is_an_input_error() -> None:
    plan = check_plan(make_plan("square_prism", "1", []))
    with pytest.raises(InputError):
        run_trial(plan, arm="ur5")
    with pytest.raises(InputError):
        run_trial(plan, arm="floating", params={"gravity": 1})
    with pytest.raises(InputError):
        check_plan({"schema": "nope"})  # a document is checked at the file boundary
    with pytest.raises(TypeError, match="PlanFile record"):
        run_trial({"schema": "nope"})  # type: ignore[arg-type]


def test_simulate_checks_the_plan_once_and_steps_reach_executors_as_records(
        cli, tmp_path, monkeypatch) -> None:
    """`simulate` validates the plan file once (the CLI's check; run_trial takes the record),
    and every executor is given the step as a `PlanStep` record, not a dict."""
    from vftwin.plugins import twin_registry
    from vftwin.schemas.plan import PlanFile, PlanStep
    from vftwin.twin import plan_check

    checked: list[type] = []
    parse = plan_check.parse
    monkeypatch.setattr(plan_check, "parse", lambda m, *a: checked.append(m) or parse(m, *a))
    given: list[object] = []
    executors = twin_registry().entries["executor"]
    real = executors["move_up"].obj
    spy = type(real)(real.name, lambda twin, step: (given.append(step), real.execute(twin, step)))
    monkeypatch.setitem(executors, "move_up", dataclasses.replace(executors["move_up"], obj=spy))
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(json.dumps(make_plan("square_prism", "1", ["move_up"])))
    code, out, err = cli("simulate", plan_file, "--arm", "floating", "--json")
    assert code == 0, err
    assert checked == [PlanFile]
    assert len(given) == 1 and isinstance(given[0], PlanStep)
    assert given[0].arm.motion == "translate" and given[0].arm.distance == 0.005
    res = json.loads(out)
    assert res["executed_steps"] == 1 and res["steps"][0]["primitive"] == "move_up"


# one default-noise trial of hexagonal_prism_tall/3 (campaign seed 0, trial 1): the left finger
# stopped at its noisy planned angle 0.6 mm short of the 0.4 % smaller object, and the right pad
# wedged the object against the table (5.9 N) instead of squeezing it against the left pad
WEDGED_SEED = 453083167
WEDGED = {"pad_mu_high": 1.7032850066532461, "pad_mu_low": 0.0480773371700262,
          "object_mu": 1.203474684403292, "mass_scale": 0.9233548924762446,
          "size_scale": 0.9958972095305783,
          "grasp_offset": [0.000541617996498633, -0.002154899081339757, 0.0019323607166153482],
          "finger_noise": 0.005, "arm_noise": 0.0005}


@pytest.mark.slow
def test_the_start_grasp_closes_the_position_finger_onto_an_object_it_stopped_short_of(planned):
    plan = check_plan(planned("hexagonal_prism_tall/3"))
    plan = plan.model_copy(update={"steps": plan.steps[:1]})
    res = run_trial(plan, seed=WEDGED_SEED, params=WEDGED)
    assert res["drop_step"] != -1, res["drop_reason"]
    forces = {s: f["normal_force"] for s, f in res["start"]["measured"]["fingers"].items()}
    assert min(forces.values()) > 0.5, forces


@pytest.mark.parametrize("params", [{"hand_heading": "abc"}, {"pad_mu_high": [1.0]},
                                    {"grasp_offset": [0.0, "x", 0.0]}, {"seed": "one"}])
def test_a_twin_parameter_that_is_not_a_number_is_the_users_error(params):
    from vftwin.errors import InputError
    from vftwin.twin.params import TwinParams

    with pytest.raises(InputError, match=next(iter(params))):
        TwinParams.from_dict(0, {}, params)
