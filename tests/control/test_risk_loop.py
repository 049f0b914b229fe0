"""The closed loop's risk rules (docs/risk.md, "Closed loop"): re-plans with the plan's
risk lambda, a stop when the remaining steps' predicted success is below the overlap
already held, and a residual the rest of the plan carries to the goals kept (no re-plan)."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from tests.control.test_controller import measured_from
from vftwin.control.controller import Controller, ControlSettings
from vftwin.errors import InputError

MID = 9  # square_prism/2: after the rotation, three slides left; left 100 %, right 80 % in
NO_FOLLOW = ControlSettings(follow_plan=False)  # mid-plan residuals re-planned


def _at(plan: dict[str, Any], k: int, settings: ControlSettings | None = None) -> Controller:
    """A controller whose plan has executed its first k steps as predicted."""
    ctl = Controller.from_plan(plan, settings)
    ctl.memory.next_index = ctl.memory.executed = k
    ctl.memory.expected = plan["steps"][k - 1]["after"] if k else plan["start"]
    return ctl


def _success(ctl: Controller, start: int, p: float) -> Controller:
    """`ctl` with the predicted success of its plan's steps from `start` on set to p (the
    controller re-annotates the plan it is given with the installed model: values set in
    the plan document would not reach it)."""
    for s in ctl.memory.steps[start:]:
        s["predicted_success"] = p
    return ctl


def test_replans_with_the_plans_risk_lambda(plan_doc: dict[str, Any]) -> None:
    assert Controller.from_plan(plan_doc).settings.planner.risk == 0.0
    doc = copy.deepcopy(plan_doc)
    doc["totals"]["risk"] = 50.0
    ctl = Controller.from_plan(doc)
    assert ctl.settings.planner.risk == 50.0
    ctl.settings = ControlSettings(planner=ctl.settings.planner, follow_plan=False)
    assert ctl.settings.record()["risk"] == 50.0
    d = ctl.next(measured_from(doc, doc["start"], dd=0.003))  # 3 mm off: a re-plan
    assert d.record["replanned"] is True
    # the re-plan's steps carry their predicted success (the value stop reads them)
    assert all(0 < s["predicted_success"] < 1 for s in ctl.memory.steps)


def test_stops_when_the_rest_is_worth_less_than_what_is_held(plan_doc: dict[str, Any]) -> None:
    doc = plan_doc
    snap = doc["steps"][MID - 1]["after"]
    # three steps left: p 0.125 < 0.8 held
    d = _success(_at(doc, MID), MID, 0.5).next(measured_from(doc, snap))
    assert d.action == "stop" and d.reason.startswith("stopping holds more")
    assert d.record["value_stop"] is True and d.record["remaining_success"] == 0.125
    off = _success(_at(doc, MID, ControlSettings(value_stop=False)), MID, 0.5)
    assert off.next(measured_from(doc, snap)).action == "step"
    # 0.857 > 0.8: going on is worth more
    assert _success(_at(doc, MID), MID, 0.95).next(measured_from(doc, snap)).action == "step"
    # nothing held yet (outside the goals): even a risky rest goes on
    assert _success(_at(doc, 0), 0, 0.01).next(measured_from(doc, doc["start"])).action == "step"


def test_a_residual_the_rest_carries_into_the_goals_is_kept(
    plan_doc: dict[str, Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    """1 mm short with a 0.2 mm threshold: re-planned while the shifted rest misses the goals
    (the paper's goals fit the pads exactly); kept when it reaches them (overlaps patched),
    but never across a rotation."""
    cfg = ControlSettings(position_m=0.0002, refuse_riskier=False, follow_plan=False)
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
    off = _at(
        plan_doc,
        MID,
        ControlSettings(
            position_m=0.0002, keep_harmless=False, refuse_riskier=False, follow_plan=False
        ),
    )
    assert off.next(measured_from(plan_doc, snap, dd=-0.001)).record["replanned"] is True
    # before the rotation (step 8): the shifted rest turns the object: re-planned
    rot = [i for i, s in enumerate(plan_doc["steps"]) if s["primitive"].startswith("rotate")][0]
    d = _at(plan_doc, rot, cfg).next(
        measured_from(plan_doc, plan_doc["steps"][rot - 1]["after"], dd=-0.001)
    )
    assert d.record["replanned"] is True


def test_a_replan_riskier_than_the_rest_of_the_plan_is_refused(
    plan_doc: dict[str, Any],
) -> None:
    """3 mm off mid-plan: the re-plan replaces the plan when its predicted success is not
    below the rest's, and is refused (the plan kept, its next step executed) when it is;
    never once the faces are not the predicted ones, nor with the rule off."""
    snap = plan_doc["steps"][MID - 1]["after"]
    doc = plan_doc
    # the rest never drops: any re-plan is riskier
    ctl = _success(_at(doc, MID, NO_FOLLOW), MID, 1.0)
    d = ctl.next(measured_from(doc, snap, dd=0.003))
    assert d.record["replanned"] is True
    assert d.record["kept_plan"].startswith("riskier re-plan")
    assert 0 < d.record["replan_success"] < 1.0
    assert d.step is not None and d.step.primitive == doc["steps"][MID]["primitive"]
    assert ctl.memory.next_index == MID + 1  # the current plan goes on
    off = _success(
        _at(doc, MID, ControlSettings(refuse_riskier=False, follow_plan=False)), MID, 1.0
    )
    d = off.next(measured_from(doc, snap, dd=0.003))
    assert d.record["replanned"] is True and "kept_plan" not in d.record
    assert off.memory.next_index == 1  # the re-plan's first step
    ctl = _success(_at(doc, MID, NO_FOLLOW), MID, 0.001)  # the rest is riskier: re-planned
    d = ctl.next(measured_from(doc, snap, dd=0.003))
    assert "kept_plan" not in d.record and ctl.memory.next_index == 1


def test_a_replan_past_its_time_limit_keeps_the_plan(
    plan_doc: dict[str, Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A re-plan whose heuristic passes the attempt's time limit (a PluginError from the
    search) is no plan: the current plan is kept and the trial goes on, not an error."""
    import vftwin.planner.api as api
    from vftwin.errors import PluginError

    def late(*a: Any, **k: Any) -> Any:
        raise PluginError("heuristic 'unfold' did not return within the time limit of 5 s")

    monkeypatch.setattr(api, "solve", late)
    snap = plan_doc["steps"][MID - 1]["after"]
    ctl = _at(plan_doc, MID, NO_FOLLOW)
    d = ctl.next(measured_from(plan_doc, snap, dd=0.003))
    assert d.action == "step" and d.step is not None
    assert d.step.primitive == plan_doc["steps"][MID]["primitive"]
    assert "time limit" in d.record["kept_plan"]
    assert d.record["attempts"][0]["status"] == "plugin error"
    # the plan spent outside the goals: no plan to keep, the trial stops with the reason
    ctl = _at(plan_doc, len(plan_doc["steps"]))
    d = ctl.next(measured_from(plan_doc, plan_doc["start"]))
    assert d.action == "stop" and "time limit" in d.reason


def test_mid_plan_the_plan_is_followed_and_the_residual_corrected_once_spent(
    plan_doc: dict[str, Any],
) -> None:
    """follow_plan (the default): 3 mm off mid-plan on the predicted faces, the plan's next
    step, no re-plan; the same residual once the plan is spent is re-planned (the
    correction); faces other than the predicted ones are re-planned mid-plan too."""
    snap = plan_doc["steps"][MID - 1]["after"]
    ctl = _at(plan_doc, MID)
    d = ctl.next(measured_from(plan_doc, snap, dd=0.003))
    assert d.record["replanned"] is False and ctl.memory.replans == 0
    assert d.record["kept_plan"].startswith("following the plan on its faces")
    assert "mm off the plan" in d.record["kept_plan"]
    assert d.step is not None and d.step.primitive == plan_doc["steps"][MID]["primitive"]
    n = len(plan_doc["steps"])
    short = plan_doc["steps"][-2]["after"]  # the last slide did not slide: outside the goals
    ctl = _at(plan_doc, n)
    d = ctl.next(measured_from(plan_doc, short))
    assert d.action == "step" and d.record["replanned"] is True
    assert "kept_plan" not in d.record
    # the start's faces measured where the plan has the object after its rotation
    ctl = _at(plan_doc, MID)
    d = ctl.next(measured_from(plan_doc, plan_doc["start"]))
    assert d.record["deviation"] is None and d.record["replanned"] is True


def test_a_correction_is_re_planned_and_stops_when_it_stalls(plan_doc: dict[str, Any]) -> None:
    """Once the plan given is spent outside the goals the correction starts (`correction`
    in the decision): its residuals are re-planned, not followed; and when its last
    `correction_stall` steps did not raise the measured overlap (the same measurement
    again and again: slides that do not slide), it stops with the reason."""
    n = len(plan_doc["steps"])
    short = measured_from(plan_doc, plan_doc["steps"][-2]["after"])  # outside the goals
    ctl = _at(plan_doc, n, ControlSettings(correction_stall=3, value_stop=False))
    d = ctl.next(short)
    assert d.action == "step" and d.record["correction"] is True and d.record["replanned"]
    actions = [d.action]
    for _ in range(6):
        d = ctl.next(short)
        assert "following the plan" not in str(d.record.get("kept_plan"))
        actions.append(d.action)
        if d.action == "stop":
            break
    assert actions == ["step", "step", "step", "stop"]
    assert d.reason.startswith("the correction stalled: 3 steps")
    # 0: never stalls (the step budget ends it instead)
    ctl = _at(plan_doc, n, ControlSettings(correction_stall=0, value_stop=False, max_steps=n + 6))
    assert all(ctl.next(short).action == "step" for _ in range(5))
    with pytest.raises(InputError):
        ControlSettings(correction_stall=-1)


def test_a_correction_re_plans_a_residual_the_harmless_rule_would_keep(
    plan_doc: dict[str, Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Mid-plan a residual whose shifted rest ends in the goals is kept (harmless); in a
    correction it is re-planned: the shifted rest may keep steps no longer needed."""
    cfg = ControlSettings(position_m=0.0002, value_stop=False)
    n = len(plan_doc["steps"])
    ctl = _at(plan_doc, n, cfg)
    d = ctl.next(measured_from(plan_doc, plan_doc["steps"][-4]["after"]))  # 3 slides short
    assert d.record["correction"] is True and d.action == "step"
    assert len(ctl.memory.steps) - ctl.memory.next_index >= 1  # the correction goes on
    monkeypatch.setattr(
        type(ctl._plan_problem()), "overlaps", lambda self, s: {"left": 1.0, "right": 1.0}
    )
    assert ctl.memory.expected is not None
    d = ctl.next(measured_from(plan_doc, ctl.memory.expected, dd=-0.001))
    assert "harmless" not in str(d.record.get("kept_plan"))
    assert d.record["replanned"] is True


def test_a_plan_files_stale_predicted_success_is_recomputed(
    plan_doc: dict[str, Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A plan file keeps the predicted success of the model it was planned with; the
    controller decides on the installed model's: a plan whose values say its last three
    steps hold with 0.5 each (0.125 < the 0.8 held: a value stop) is re-annotated and goes
    on. Without a success model for the hand the plan's own values stand."""
    import vftwin.risk.cost as cost

    fresh = [s["predicted_success"] for s in plan_doc["steps"]]
    assert all(0.9 < p < 1 for p in fresh[MID:])
    stale = copy.deepcopy(plan_doc)
    for s in stale["steps"]:
        s["predicted_success"] = 0.5
    stale["totals"]["predicted_success"] = 0.5 ** len(stale["steps"])
    snap = stale["steps"][MID - 1]["after"]
    ctl = _at(stale, MID)
    assert [s["predicted_success"] for s in ctl.memory.steps] == fresh
    d = ctl.next(measured_from(stale, snap))
    assert d.action == "step" and d.record["remaining_success"] > 0.8
    monkeypatch.setattr(cost, "find_success_model", lambda hand: None)
    d = _at(stale, MID).next(measured_from(stale, snap))
    assert d.action == "stop" and d.reason.startswith("stopping holds more")


def test_a_correction_stops_before_sliding_a_finger_already_in_its_goal(
    plan_doc: dict[str, Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    """In the correction, a next step that slides a finger whose measured overlap is already
    >= goal_overlap stops the trial (it cannot raise the overlap held and can drop the
    object); a slide of a finger not yet in its goal goes on, and so does the slide with
    the rule off or mid-plan (before the correction)."""
    import dataclasses

    import vftwin.control.controller as ctl_mod

    overlap: dict[str, float] = {}  # the measured overlap the estimate reports, when set
    estimate_state = ctl_mod.estimate_state

    def patched(*a: Any, **k: Any) -> Any:
        e = estimate_state(*a, **k)
        return dataclasses.replace(e, overlap=dict(overlap)) if overlap else e

    monkeypatch.setattr(ctl_mod, "estimate_state", patched)
    n = len(plan_doc["steps"])

    def correcting(**kw: Any) -> tuple[Controller, str]:
        """A controller in its correction whose next step slides a finger (which)."""
        overlap.clear()
        ctl = _at(plan_doc, n, ControlSettings(value_stop=False, **kw))
        d = ctl.next(measured_from(plan_doc, plan_doc["steps"][-4]["after"]))  # 3 slides short
        assert d.record["correction"] is True and d.action == "step"
        nxt = ctl.memory.steps[ctl.memory.next_index]
        assert nxt.get("slide"), nxt["primitive"]  # the correction slides on
        return ctl, nxt["slide"]["finger"]

    def other(f: str) -> str:
        return "left" if f == "right" else "right"

    ctl, f = correcting()
    assert ctl.memory.expected is not None
    overlap.update({f: 0.9, other(f): 0.8})  # not in its goal yet: the slide goes on
    assert ctl.next(measured_from(plan_doc, ctl.memory.expected)).action == "step"
    ctl, f = correcting()
    assert ctl.memory.expected is not None
    overlap.update({f: 1.0, other(f): 0.8})
    d = ctl.next(measured_from(plan_doc, ctl.memory.expected))
    assert d.action == "stop" and d.record["in_goal_slide"] == f
    assert d.reason.startswith(f"the correction's next step slides the {f} finger")
    assert "0.800" in d.reason
    ctl, f = correcting(stop_in_goal_slides=False)
    assert ctl.memory.expected is not None
    overlap.update({f: 1.0, other(f): 0.8})
    assert ctl.next(measured_from(plan_doc, ctl.memory.expected)).action == "step"
    # mid-plan the plan's slide is executed whatever the measured overlap
    nxt = plan_doc["steps"][MID]
    assert nxt.get("slide")
    overlap.clear()
    overlap.update({nxt["slide"]["finger"]: 1.0, other(nxt["slide"]["finger"]): 0.8})
    d = _at(plan_doc, MID, ControlSettings(value_stop=False)).next(
        measured_from(plan_doc, plan_doc["steps"][MID - 1]["after"])
    )
    assert d.action == "step" and "in_goal_slide" not in d.record


def test_a_correction_stops_before_a_slide_with_little_pad_engagement(
    plan_doc: dict[str, Any],
) -> None:
    """In the correction, a next slide whose pad engagement (the success model's feature,
    from the estimate to the step's after state) is below `correction_min_engagement` stops
    the trial with the engagement in the decision; at or above it the slide goes on, and so
    it does mid-plan or with the rule off (0)."""
    n = len(plan_doc["steps"])

    def correction(lim: float) -> Any:
        ctl = _at(
            plan_doc,
            n,
            ControlSettings(
                value_stop=False, stop_in_goal_slides=False, correction_min_engagement=lim
            ),
        )
        return ctl.next(measured_from(plan_doc, plan_doc["steps"][-4]["after"]))  # 3 slides short

    d = correction(1.0)  # every slide engages the pads less than a full pad-height square
    assert d.action == "stop" and d.record["correction"] is True
    e = d.record["thin_slide"]
    assert 0 < e < 1
    assert d.reason.startswith("the correction's next step slides the ")
    assert f"pad engagement {e:.2f} (< 1.00)" in d.reason
    assert correction(e + 1e-3).action == "stop"
    for lim in (e, 0.0):
        d = correction(lim)
        assert d.action == "step" and "thin_slide" not in d.record
    nxt = plan_doc["steps"][MID]
    assert nxt.get("slide")  # mid-plan the plan's slide is executed whatever its engagement
    d = _at(plan_doc, MID, ControlSettings(value_stop=False, correction_min_engagement=1.0)).next(
        measured_from(plan_doc, plan_doc["steps"][MID - 1]["after"])
    )
    assert d.action == "step" and "thin_slide" not in d.record
    with pytest.raises(InputError, match="minimum pad engagement"):
        ControlSettings(correction_min_engagement=1.5)
