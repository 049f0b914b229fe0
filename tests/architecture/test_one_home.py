"""One home per concept: the planner's defaults, the noise parameters and the arms each live in
one place, and what the user types is never overridden."""

from __future__ import annotations

import json

from tests.planner.helpers import run_cli
from vftwin.campaign.noise import nominal_params
from vftwin.planner.settings import DEFAULTS, PlannerSettings, campaign_planner
from vftwin.schemas.noise import NoiseParams
from vftwin.twin.arms import ARM_DRIVERS, arm_help
from vftwin.twin.params import PERTURBATIONS


def test_a_typed_weight_is_used_as_typed_and_a_recommended_one_is_said(capsys, tmp_path) -> None:
    args = ["plan", "square_prism/1", "--search", "weighted-astar", "--heuristic", "paper"]
    rc, _, err = run_cli(capsys, [*args, "-o", str(tmp_path / "a.json")])
    assert rc == 0 and "--weight 100" in err
    assert json.loads((tmp_path / "a.json").read_text())["weight"] == 100.0
    rc, _, err = run_cli(capsys, [*args, "--weight", "1", "-o", str(tmp_path / "b.json")])
    assert rc == 0 and "note" not in err
    assert json.loads((tmp_path / "b.json").read_text())["weight"] == 1.0


def test_planner_defaults_come_from_the_settings() -> None:
    assert PlannerSettings().effective_weight == 1.0 and DEFAULTS.strategy == "astar"
    assert campaign_planner(None)["weight"] == 1.0
    assert campaign_planner({"strategy": "weighted-astar", "heuristic": "paper"})["weight"] == 100
    assert campaign_planner({"weight": 2.0, "resolution": 0.01})["resolution"] == 0.01


def test_the_noise_parameters_are_the_twins_perturbations() -> None:
    assert tuple(NoiseParams.model_fields) == PERTURBATIONS
    assert tuple(nominal_params({})) == PERTURBATIONS


def test_the_cli_lists_every_registered_arm(capsys) -> None:
    for cmd in (["simulate", "--help"], ["validate", "--help"]):
        rc, out, _ = run_cli(capsys, cmd)
        flat = " ".join(out.replace("│", " ").split()).replace("- ", "-")
        assert rc == 0 and all(name in flat for name in ARM_DRIVERS), flat
    assert arm_help().startswith("panda (hand on the Franka Panda")


def test_every_noise_parameter_is_made_from_its_one_declaration() -> None:
    from dataclasses import fields

    from vftwin.campaign.noise import FLOORS, VECTOR_KEYS
    from vftwin.robot.params import CAL_PARAMS
    from vftwin.schemas.noise_parameters import NOISE_PARAMETERS
    from vftwin.twin.params import TwinParams

    names = tuple(p.name for p in NOISE_PARAMETERS)
    assert names == PERTURBATIONS and set(CAL_PARAMS) == set(names)
    twin = TwinParams()
    assert [f.name for f in fields(TwinParams)][1:len(names) + 1] == list(names)
    assert all(getattr(twin, p.name) == p.nominal for p in NOISE_PARAMETERS)
    assert VECTOR_KEYS == {"grasp_offset": 3} and FLOORS["mass_scale"] == 0.01
    assert CAL_PARAMS["pad_mu_low"].low == 0.3 and CAL_PARAMS["arm_noise"].unit == "m"


def test_the_controllers_planner_settings_are_planner_settings() -> None:
    from vftwin.control.settings import ControlSettings

    s = ControlSettings()
    assert isinstance(s.planner, PlannerSettings)
    assert (s.planner.strategy, s.planner.heuristic) == (DEFAULTS.strategy, DEFAULTS.heuristic)
    assert s.resolutions[0] == DEFAULTS.resolution
    # the record keeps its flat keys: a record written before the planner settings moved
    # inside reads back as the same settings
    old = {"position_m": 0.0025, "angle_rad": 0.03490658503988659, "final_position_m": 0.0005,
           "goal_overlap": 0.99, "max_steps": 60, "resolutions": [0.005, 0.0025, 0.001],
           "strategy": "astar", "heuristic": "unfold", "weight": 1.0, "time_limit_s": 5.0,
           "planning_budget_s": 20.0, "node_budget": 500000, "model": None,
           "group_slides": True, "face_snap_rad": 0.3490658503988659}
    # the risk rules' keys (docs/risk.md, "Closed loop") came after: an old record lacks them
    # and reads back as their defaults
    new = {**old, "risk": 0.0, "value_stop": True, "keep_harmless": True,
           "refuse_riskier": True, "follow_plan": True,
           "correction_stall": 5, "stop_in_goal_slides": True,
           "correction_min_engagement": 0.25}
    # and the re-plans' budgets count expansions, the time limits a safety net: an old
    # record reads back with its time budgets and no expansion budget
    now = {**new, "time_limit_s": 60.0, "planning_budget_s": 120.0, "node_budget": 30000,
           "planning_budget_nodes": 120000}
    assert s.record() == now and ControlSettings.from_record(now) == s
    was = ControlSettings.from_record(old)
    assert was.record() == {**new, "planning_budget_nodes": None}
    assert ControlSettings.from_record(new) == was
    quick = ControlSettings.from_record({**old, "time_limit_s": 1.0, "strategy": "greedy"})
    assert quick.time_limit_s == 1.0 and quick.planner.strategy == "greedy"
    assert quick.record()["time_limit_s"] == 1.0
