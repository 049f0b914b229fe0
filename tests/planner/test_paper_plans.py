"""tools/paper_plans.py: the authors' action sequences as plan files the twin takes, and the
physics model's refusal of the ones it cannot execute, with the step and the reason."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.tool_loader import load_tool

ROOT = Path(__file__).resolve().parents[2]


def _tool():
    return load_tool("paper_plans")


def test_authors_plans_replay_into_plan_files(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    from vftwin.twin.plan_check import check_plan

    paper = json.loads((ROOT / "tests" / "data" / "paper_tasks.json").read_text())
    want = {t["id"]: t["reference"].get("actions") for t in paper["tasks"]}
    tasks = ["square_prism/2", "rectangular_prism_small/3"]
    assert _tool().main([str(tmp_path), "--tasks", *tasks]) == 0
    for t in tasks:
        doc = json.loads((tmp_path / (t.replace("/", "__") + ".json")).read_text())
        check_plan(doc)
        assert [s["primitive"] for s in doc["steps"]] == want[t]
        assert doc["model"] == "reference" and doc["status"] == "solved"
    # the physics model refuses the small prism's rotation: the pads' friction is too low
    out_dir = tmp_path / "physics"
    assert _tool().main([str(out_dir), "--model", "physics", "--tasks", *tasks]) == 0
    out = capsys.readouterr().out
    assert "rectangular_prism_small/3: not written: step 6 (rotate_ccw): constraint " \
           "roll_friction" in out
    assert not (out_dir / "rectangular_prism_small__3.json").exists()
    assert (out_dir / "square_prism__2.json").exists()


def test_unknown_task_file_is_a_clear_error(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    assert _tool().main([str(tmp_path), "--paper", str(tmp_path / "missing.json")]) == 2
    assert "error:" in capsys.readouterr().err
