"""The open/closed comparison from campaign records (no twin)."""

from __future__ import annotations

from typing import Any

from vftwin.control.report import compare_loops, markdown


def rec(task: str, trial: int, dropped: bool, left: float, right: float,
        control: dict[str, Any] | None = None) -> dict[str, Any]:
    return {"task": task, "trial": trial, "status": "ok", "dropped": dropped,
            "overlap": {"left": left, "right": right}, "executed_steps": 2,
            "sim_time_s": 10.0, "steps": [{"centroid_error_mm": 1.0,
                                           "rotation_error_deg": 2.0}], "control": control}


def test_side_by_side_and_recovery(tmp_path: Any) -> None:
    ctl = {"replans": 2, "executed_steps": 3, "planning_time_s": 0.5, "cost_executed": 7.0}
    opened = [rec("a/1", 0, False, 0.8, 1.0), rec("a/1", 1, True, 0.0, 0.0),
              rec("a/1", 2, False, 1.0, 1.0)]
    closed = [rec("a/1", 0, False, 1.0, 1.0, ctl), rec("a/1", 1, True, 0.0, 0.0, ctl),
              rec("a/1", 2, False, 1.0, 0.995, {**ctl, "planning_time_s": 1.5})]
    plans = {"a/1": {"steps": [{"cost": 1.0}, {"cost": 4.0}, {"cost": 9.0}]}}
    doc = compare_loops(opened, closed, open_dir=tmp_path / "o", closed_dir=tmp_path / "c",
                        noise="default", plans=plans)
    assert doc["open"]["failures"] == 1 and doc["closed"]["failures"] == 1
    assert doc["open"]["overlap"]["left"]["mean"] == 0.9
    assert doc["closed"]["overlap"]["left"]["mean"] == 1.0
    assert doc["recovery"] == {"open_failed": 2, "closed_recovered": 1}
    assert doc["open"]["cost_executed"]["mean"] == 5.0  # the plan's first two steps
    assert doc["closed"]["cost_executed"]["mean"] == 7.0
    assert doc["closed"]["planning_time_s"] == {"median": 0.5, "max": 1.5, "total": 2.5}
    assert doc["closed"]["planning_per_sim_time"] == {"median": 0.05, "max": 0.15}
    md = markdown(doc)
    assert "| failure rate (95 % interval) | 1/3" in md and "2.7 mm" in md
