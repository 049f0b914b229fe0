"""The closed loop's risk rules (docs/risk.md, "Closed loop"): re-plans with the plan's
risk lambda, a stop when the remaining steps' predicted success is below the overlap
already held, and a residual the rest of the plan carries to the goals kept (no re-plan)."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from tests.control.test_controller import measured_from
from vftwin.control.controller import Controller, ControlSettings

MID = 9  # square_prism/2: after the rotation, three slides left; left 100 %, right 80 % in


def _at(plan: dict[str, Any], k: int, settings: ControlSettings | None = None) -> Controller:
    """A controller whose plan has executed its first k steps as predicted."""
    ctl = Controller.from_plan(plan, settings)
    ctl.memory.next_index = ctl.memory.executed = k
    ctl.memory.expected = plan["steps"][k - 1]["after"] if k else plan["start"]
    return ctl


def test_replans_with_the_plans_risk_lambda(plan_doc: dict[str, Any]) -> None:
    assert Controller.from_plan(plan_doc).settings.planner.risk == 0.0
    doc = copy.deepcopy(plan_doc)
    doc["totals"]["risk"] = 50.0
    ctl = Controller.from_plan(doc)
    assert ctl.settings.planner.risk == 50.0
    assert ctl.settings.record()["risk"] == 50.0
    d = ctl.next(measured_from(doc, doc["start"], dd=0.003))  # 3 mm off: a re-plan
    assert d.record["replanned"] is True
    # the re-plan's steps carry their predicted success (the value stop reads them)
    assert all(0 < s["predicted_success"] < 1 for s in ctl.memory.steps)


def test_stops_when_the_rest_is_worth_less_than_what_is_held(plan_doc: dict[str, Any]) -> None:
    doc = copy.deepcopy(plan_doc)
    for s in doc["steps"][MID:]:
        s["predicted_success"] = 0.5  # three steps left: p 0.125 < 0.8 held
    snap = doc["steps"][MID - 1]["after"]
    d = _at(doc, MID).next(measured_from(doc, snap))
    assert d.action == "stop" and d.reason.startswith("stopping holds more")
    assert d.record["value_stop"] is True and d.record["remaining_success"] == 0.125
    off = _at(doc, MID, ControlSettings(value_stop=False)).next(measured_from(doc, snap))
    assert off.action == "step"
    for s in doc["steps"][MID:]:
        s["predicted_success"] = 0.95  # 0.857 > 0.8: going on is worth more
    assert _at(doc, MID).next(measured_from(doc, snap)).action == "step"
    # nothing held yet (outside the goals): even a risky rest goes on
    for s in doc["steps"]:
        s["predicted_success"] = 0.01
    assert _at(doc, 0).next(measured_from(doc, doc["start"])).action == "step"


def test_a_residual_the_rest_carries_into_the_goals_is_kept(
    plan_doc: dict[str, Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    """1 mm short with a 0.2 mm threshold: re-planned while the shifted rest misses the goals
    (the paper's goals fit the pads exactly); kept when it reaches them (overlaps patched),
    but never across a rotation."""
    cfg = ControlSettings(position_m=0.0002)
    snap = plan_doc["steps"][MID - 1]["after"]
    d = _at(plan_doc, MID, cfg).next(measured_from(plan_doc, snap, dd=-0.001))
    assert d.record["replanned"] is True and "kept_plan" not in d.record
    ctl = _at(plan_doc, MID, cfg)
    monkeypatch.setattr(
        type(ctl._plan_problem()), "overlaps", lambda self, s: {"left": 1.0, "right": 1.0}
    )
    d = ctl.next(measured_from(plan_doc, snap, dd=-0.001))
    assert d.record["replanned"] is False and d.record["kept_plan"].startswith("harmless")
    assert d.step is not None and d.step.primitive == plan_doc["steps"][MID]["primitive"]
    off = _at(plan_doc, MID, ControlSettings(position_m=0.0002, keep_harmless=False))
    assert off.next(measured_from(plan_doc, snap, dd=-0.001)).record["replanned"] is True
    # before the rotation (step 8): the shifted rest turns the object: re-planned
    rot = [i for i, s in enumerate(plan_doc["steps"]) if s["primitive"].startswith("rotate")][0]
    d = _at(plan_doc, rot, cfg).next(
        measured_from(plan_doc, plan_doc["steps"][rot - 1]["after"], dd=-0.001)
    )
    assert d.record["replanned"] is True
