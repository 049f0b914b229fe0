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
