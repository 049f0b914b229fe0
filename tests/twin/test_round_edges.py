"""The curved prism's edge radius decides its plan 1 under the `robot` profile (issue 31,
docs/robot.md "Traced: why the twin drops the curved prism"): with the shipped 4 mm edges the
authors' d_max grasp leaves the high pad ~6 mm of flat face and the object rolls off it in a
`slide_left_down`; the sharp copy (the box primitive) holds on the same trial seeds and draws.
`tools/round_edge_probe.py` makes the copies."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from tests.tool_loader import load_tool
from vftwin.campaign.noise import load_profile
from vftwin.errors import InputError

probe_tool = load_tool("round_edge_probe")


@pytest.fixture(scope="module")
def authors_plans(tmp_path_factory: pytest.TempPathFactory) -> Path:
    paper_plans = load_tool("paper_plans")
    out = tmp_path_factory.mktemp("plans")
    tasks = ["rectangular_prism_curved/1", "hexagonal_prism_tall/1"]
    assert paper_plans.main([str(out), "--tasks", *tasks]) == 0
    return out


def _plan(folder: Path, name: str) -> dict[str, Any]:
    return json.loads((folder / f"{name}.json").read_text())


def test_the_rounded_prism_rolls_off_the_high_pad_where_the_sharp_one_holds(
    authors_plans: Path,
) -> None:
    doc = _plan(authors_plans, "rectangular_prism_curved__1")
    robot = load_profile("robot")
    rounded = probe_tool.probe(doc, 0.004, robot, 2, 0)  # the calibration's first two seeds
    sharp = probe_tool.probe(doc, 0.0, robot, 2, 0)
    assert rounded["dropped"] == 2
    assert {r["primitive"] for r in rounded["runs"]} == {"slide_left_down"}
    assert sharp["dropped"] == 0 and sharp["errors"] == 0


def test_a_copy_changes_only_the_radius(authors_plans: Path) -> None:
    doc = _plan(authors_plans, "rectangular_prism_curved__1")
    copy = probe_tool.with_radius(doc, 0.001)
    assert copy["object_spec"]["shape"]["round_edges"] == 0.001
    assert doc["object_spec"]["shape"]["round_edges"] == 0.004  # the plan itself untouched
    copy["object_spec"]["shape"]["round_edges"] = 0.004
    assert copy == doc


def test_bad_input_is_one_line_and_exit_2(
    authors_plans: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(InputError, match="not a box with round_edges"):
        probe_tool.with_radius(_plan(authors_plans, "hexagonal_prism_tall__1"), 0.001)
    plan = str(authors_plans / "rectangular_prism_curved__1.json")
    assert probe_tool.main([plan, "--radius", "4"]) == 2
    assert "did you give mm?" in capsys.readouterr().err
    assert probe_tool.main([plan, "--radius", "0", "--trials", "0"]) == 2
