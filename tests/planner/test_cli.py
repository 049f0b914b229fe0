"""CLI: --json prints exactly one JSON object; plan files carry what the twin executes."""

from __future__ import annotations

import json

from tests.planner.helpers import run_cli, run_json


def test_plan_json_shape(capsys):
    rc, doc = run_json(capsys, ["plan", "square_prism/3"])
    assert rc == 0
    assert {"status", "cost", "actions", "stats", "final"} <= set(doc)
    assert {"expanded", "generated", "time_s"} <= set(doc["stats"])
    assert set(doc["final"]["overlap"]) == {"left", "right"}
    assert doc["status"] == "solved" and doc["actions"][-1] == "pivot"


def test_plan_file(capsys, tmp_path):
    f = tmp_path / "p.json"
    rc, out, err = run_cli(capsys, ["plan", "square_prism/1", "-o", str(f)])
    assert rc == 0 and f.exists()
    plan = json.loads(f.read_text())
    assert plan["schema"] == "vftwin-plan/1" and plan["task"] == "square_prism/1"
    assert plan["object_spec"]["name"] == "square_prism"
    fams = {s["family"] for s in plan["steps"]}
    assert {"move", "slide", "rotate", "pivot"} <= fams
    for s in plan["steps"]:
        assert set(s["pads"].values()) <= {"high", "low"}
        assert set(s["control"].values()) <= {"position", "torque"}
        assert s["finger_angles"]["left"] > 0 and s["finger_angles"]["right"] > 0
        assert {"left", "right"} == set(s["after"]["contact"])
        assert s["after"]["contact"]["left"]["polygon"]
    assert plan["totals"]["cost"] == sum(s["cost"] for s in plan["steps"])
    assert plan["totals"]["goal_reached"] is True
    # MODEL.md §3 table: pads and control modes per primitive
    table = {
        "slide_left_down": ({"left": "low", "right": "high"}, "left"),
        "slide_left_up": ({"left": "low", "right": "high"}, "right"),
        "slide_right_down": ({"left": "high", "right": "low"}, "right"),
        "slide_right_up": ({"left": "high", "right": "low"}, "left"),
        "rotate_cw": ({"left": "high", "right": "high"}, "left"),
        "rotate_ccw": ({"left": "high", "right": "high"}, "right"),
    }
    seen = 0
    for s in plan["steps"]:
        if s["primitive"] in table:
            pads, pos = table[s["primitive"]]
            assert s["pads"] == pads
            assert s["control"][pos] == "position"
            assert "torque" in s["control"].values()
            seen += 1
    assert seen >= 3


def test_json_outputs_are_single_objects(capsys):
    for args in (
        ["objects", "list"],
        ["objects", "show", "square_prism"],
        ["tasks", "list"],
        ["plugins", "list"],
    ):
        rc, out, _ = run_cli(capsys, args + ["--json"])
        assert rc == 0
        json.loads(out)  # exactly one JSON document


def test_infeasible_task_exit_code(capsys):
    rc, doc = run_json(capsys, ["plan", "rectangular_prism_large/2", "--model", "reference"])
    assert rc == 3 and doc["status"] == "infeasible" and doc["model"] == "reference"
    # rolling (the physics model's landing) reaches it; the joints along the roll forbid it
    rc, doc = run_json(capsys, ["plan", "rectangular_prism_large/2"])
    assert rc == 3 and doc["model"] == "physics"
    # (and the slides that take it there switch between chains 8-14 deg apart: 30 x 40 mm
    # between a 30 mm palm's fingers, never parallel)
    rc, doc = run_json(capsys, ["plan", "rectangular_prism_large/2", "--disable-constraint",
                                "roll_joint_limits", "--disable-constraint",
                                "slide_chain_switch"])
    assert rc == 0 and doc["status"] == "solved"
    assert "rotate_cw" in doc["actions"] or "rotate_ccw" in doc["actions"]
    # the hand before calibration (pad friction 1.0) cannot roll the 20 x 30 mm box at all;
    # the calibrated one (1.6) can
    rc, doc = run_json(capsys, ["plan", "rectangular_prism_small/1", "--hand",
                                "reference-uncalibrated"])
    assert rc == 3 and doc["status"] == "infeasible"
    rc, doc = run_json(capsys, ["plan", "rectangular_prism_small/1"])
    assert rc == 0 and doc["status"] == "solved"


def test_unknown_model_is_one_line(capsys):
    rc, _, err = run_cli(capsys, ["plan", "square_prism/1", "--model", "nope"])
    assert rc != 0
    assert "no planner model 'nope' (known: physics, physics-touching, reference)" in err


def test_bad_option_values(capsys):
    rc, _, err = run_cli(capsys, ["plan", "square_prism/1", "--search", "nope"])
    assert rc != 0 and "no strategy named 'nope'" in err
    rc, _, err = run_cli(capsys, ["plan", "square_prism/1", "--resolution", "0"])
    assert rc != 0 and "resolution" in err
    rc, _, err = run_cli(
        capsys, ["plan", "square_prism/1", "--search", "weighted-astar", "--weight", "-1"]
    )
    assert rc != 0 and "weight" in err


def test_human_output(capsys):
    rc, out, _ = run_cli(capsys, ["plan", "rectangular_prism_small/2", "--model", "reference"])
    assert rc == 0 and "solved" in out and "rotate_cw" in out
