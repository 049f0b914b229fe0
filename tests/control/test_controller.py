"""The controller without the twin: measured states made from the plan's own predictions."""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
import pytest

from vftwin.control.controller import Controller, ControlSettings
from vftwin.control.estimate import estimate_state
from vftwin.errors import InputError


def measured_from(plan: dict[str, Any], snap: dict[str, Any], dd: float = 0.0) -> dict[str, Any]:
    """The measured state a perfect sensor reports at the predicted snapshot `snap`, with
    both fingers' d shifted by `dd` (m)."""
    from vftwin.model.hand import Hand
    from vftwin.model.objects import object_from_spec
    from vftwin.schemas.plan import Snapshot
    from vftwin.twin.grasp_frames import object_in_hand

    obj = object_from_spec(plan["object_spec"])
    hand = Hand.from_spec(plan["hand_spec"])
    oh = object_in_hand(obj, Snapshot.model_validate(snap), hand, align="left")
    st = snap["state"]
    fingers = {}
    for side in ("left", "right"):
        c = snap["contact"][side]
        fingers[side] = {
            "face": c["face"],
            "normal_force": 3.0,
            "n_points": 4,
            "theta": snap["finger_angles"][side],
            "d": float(st[f"d_{side}"]) + dd,
            "z": float(st["z"]),
            "tilt_deg": 0.0,
            "footprint": c["polygon"],
        }
    return {"fingers": fingers, "object_in_hand": {"position": oh.t.tolist(), "R": oh.R.tolist()}}


def test_estimate_recovers_the_predicted_state(plan_doc: dict[str, Any]) -> None:
    ctl = Controller.from_plan(plan_doc)
    for snap in [plan_doc["start"]] + [s["after"] for s in plan_doc["steps"][:6]]:
        est = estimate_state(ctl.obj, ctl.space, ctl.goals, measured_from(plan_doc, snap))
        st = snap["state"]
        assert est.start is not None and est.state is not None
        assert (est.start.left_face, est.start.right_face) == (st["left_face"], st["right_face"])
        assert np.allclose(est.start.distal, st["distal"], atol=1e-6)
        assert est.start.d_left == pytest.approx(st["d_left"], abs=1e-9)
        assert est.residual["angle_rad"] < 1e-6
        assert est.residual["position_m"] < 1e-6


def test_keeps_the_plan_below_the_threshold(plan_doc: dict[str, Any]) -> None:
    """0.5 mm off (threshold 1 mm): the plan's own steps, in order, no re-plan."""
    ctl = Controller.from_plan(plan_doc, ControlSettings(position_m=0.001))
    snap = plan_doc["start"]
    for step in plan_doc["steps"][:5]:
        d = ctl.next(measured_from(plan_doc, snap, dd=0.0005))
        assert d.action == "step"
        assert d.record["replanned"] is False
        assert d.step is not None and d.step.primitive == step["primitive"]
        assert d.record["deviation"]["d_left_m"] == pytest.approx(0.0005, abs=1e-6)
        snap = step["after"]
    assert ctl.memory.replans == 0


def test_replans_above_the_threshold(plan_doc: dict[str, Any]) -> None:
    """3 mm off the start: a re-plan from the measured state, recorded with its cost (with
    follow_plan off: on, the plan is followed and corrected once spent, test_risk_loop)."""
    ctl = Controller.from_plan(
        plan_doc, ControlSettings(position_m=0.001, follow_plan=False, refuse_riskier=False)
    )
    d = ctl.next(measured_from(plan_doc, plan_doc["start"], dd=0.003))
    assert d.action == "step"
    assert d.record["replanned"] is True
    assert "mm off the plan" in d.record["why_replan"]
    assert d.record["plan_cost"] is not None and d.record["planning_time_s"] > 0
    # the new plan starts where the object is: 3 mm further than the old plan's start
    assert ctl.memory.steps != plan_doc["steps"]


def test_follows_the_plan_once_the_planning_budget_is_spent(plan_doc: dict[str, Any]) -> None:
    """3 mm off, but no re-planning time left: the current plan's next step, recorded why;
    with time left the same measurement re-plans."""
    m = measured_from(plan_doc, plan_doc["start"], dd=0.003)
    ctl = Controller.from_plan(
        plan_doc, ControlSettings(position_m=0.001, follow_plan=False, planning_budget_s=0.0)
    )
    d = ctl.next(m)
    assert d.action == "step" and d.record["replanned"] is False
    assert d.step is not None and d.step.primitive == plan_doc["steps"][0]["primitive"]
    assert "budget" in d.record["kept_plan"] and ctl.memory.replans == 0
    ctl = Controller.from_plan(
        plan_doc, ControlSettings(position_m=0.001, follow_plan=False, planning_budget_s=30.0)
    )
    assert ctl.next(m).record["replanned"] is True
    with pytest.raises(InputError):
        ControlSettings(planning_budget_s=-1.0)


def test_stops_inside_the_goals_and_after_the_budget(plan_doc: dict[str, Any]) -> None:
    last = plan_doc["steps"][-1]["after"]
    ctl = Controller.from_plan(plan_doc)
    d = ctl.next(measured_from(plan_doc, last))
    assert d.action == "stop" and d.reason.startswith("goal reached")
    ctl = Controller.from_plan(plan_doc, ControlSettings(max_steps=0))
    d = ctl.next(measured_from(plan_doc, plan_doc["start"]))
    assert d.action == "stop" and "budget" in d.reason


def test_stops_when_a_pad_lost_contact(plan_doc: dict[str, Any]) -> None:
    m = measured_from(plan_doc, plan_doc["start"])
    m["fingers"]["right"] = {"face": None, "normal_force": 0.0, "n_points": 0, "theta": 1.0}
    d = Controller.from_plan(plan_doc).next(m)
    assert d.action == "stop" and "right pad touches no face" in d.reason


def test_bad_measured_state_names_the_field(plan_doc: dict[str, Any]) -> None:
    m = measured_from(plan_doc, plan_doc["start"])
    m["fingers"]["left"]["theta"] = "north"
    with pytest.raises(InputError, match="fingers.left.theta"):
        Controller.from_plan(plan_doc).next(m)
    m = copy.deepcopy(measured_from(plan_doc, plan_doc["start"]))
    m["fingers"]["left"]["face"] = "99"
    with pytest.raises(InputError, match="not a face"):
        Controller.from_plan(plan_doc).next(m)
    with pytest.raises(InputError):
        ControlSettings(angle_rad=-math.radians(1))


def test_no_progress_keeps_the_current_plan(plan_doc: dict[str, Any]) -> None:
    """The same measurement after the re-planned step (a slide that did not slide): the
    re-plan finds no cheaper plan, so the current plan goes on instead of repeating itself."""
    ctl = Controller.from_plan(
        plan_doc, ControlSettings(position_m=0.001, follow_plan=False, refuse_riskier=False)
    )
    m = measured_from(plan_doc, plan_doc["start"], dd=0.003)
    first = ctl.next(m)
    plan_after_first = list(ctl.memory.steps)
    second = ctl.next(m)
    assert first.record["replanned"] and second.record["replanned"]
    assert second.record["kept_plan"] == "no progress since the last re-plan"
    assert ctl.memory.steps == plan_after_first
    assert second.step is not None and second.step.primitive == plan_after_first[1]["primitive"]


def test_a_face_slid_behind_the_joint_is_a_state(plan_doc: dict[str, Any]) -> None:
    """d < 0 (the proximal edge behind the finger's joint) is measured in the twin under
    stress noise: a state to plan from (the pad held at the hand's range), not bad input."""
    m = measured_from(plan_doc, plan_doc["start"])
    m["fingers"]["left"]["d"] = -0.002
    d = Controller.from_plan(plan_doc, ControlSettings(follow_plan=False)).next(m)
    assert d.record["estimate"]["state"]["d_left"] == -0.002
    assert d.record["replanned"] is True


def _switches(steps: list[dict[str, Any]]) -> int:
    """Chain switches (consecutive slides along different fingers) in a plan's steps."""
    n, last = 0, None
    for s in steps:
        finger = (s.get("slide") or {}).get("finger")
        n += finger is not None and last is not None and finger != last
        last = finger
    return n


def test_replans_group_their_slides_by_finger() -> None:
    """square_prism/1: a slide along the left finger falls 3 mm short; the re-plan (the same
    cost in any order of its slides) switches fingers less with grouping than in the search's
    own order, which alternates after the rotation (vftwin/planner/grouping.py)."""
    from vftwin.planner.api import plan

    doc = plan("square_prism/1", time_limit=60).to_json()  # the plan file's document
    k = 5
    assert doc["steps"][k]["primitive"].startswith("slide_left_")
    got = {}
    for group in (True, False):
        # refuse_riskier off: the success model rates the ungrouped re-plan (more chain
        # switches) a little riskier than the plan's rest and keeps the plan
        ctl = Controller.from_plan(
            copy.deepcopy(doc),
            ControlSettings(group_slides=group, follow_plan=False, refuse_riskier=False),
        )
        snap = doc["start"]
        for step in doc["steps"][: k + 1]:
            ctl.next(measured_from(doc, snap))
            snap = step["after"]
        short = copy.deepcopy(snap)
        short["state"]["d_left"] = float(short["state"]["d_left"]) - 0.003
        d = ctl.next(measured_from(doc, short))
        assert d.record["replanned"] is True
        got[group] = (d.record["plan_cost"], _switches(ctl.memory.steps))
    assert got[True][0] == got[False][0]  # the same cost
    assert got[True][1] < got[False][1]


def _turned_start(angle_deg: float):
    """hexagonal_prism_short/1 held on lateral faces 6 / 3 with the distal turned `angle_deg`
    in face 6 from the prism's axis: where a roll onto the end faces that did not finish
    leaves it under default noise (measured 11.6 deg)."""
    from vftwin.control.estimate import Estimate
    from vftwin.model.objects import StartGrasp

    ctl = Controller("hexagonal_prism_short/1")
    n = ctl.obj.faces["6"].normal
    across = np.cross(n, np.array([0.0, 0.0, 1.0]))
    a = math.radians(angle_deg)
    u = math.cos(a) * np.array([0.0, 0.0, 1.0]) + math.sin(a) * across / np.linalg.norm(across)
    start = StartGrasp("6", "3", tuple(float(x) for x in u), 0.087, 0.115, -0.002)
    return ctl, Estimate(start, ctl.space.start_state(start))


def test_no_plan_from_a_turned_distal_replans_from_the_faces_own_direction() -> None:
    ctl, est = _turned_start(11.6)
    rec: dict[str, Any] = {}
    assert ctl._replan(est, rec, 20.0) is None  # a plan
    assert rec["face_snap_deg"] == pytest.approx(11.6, abs=0.01)
    assert ctl.memory.steps[0]["primitive"].startswith("rotate_")
    assert ctl.memory.expected["state"]["distal"] == pytest.approx([0.0, 0.0, 1.0], abs=1e-9)
    # switched off: no plan from there, as before
    ctl, est = _turned_start(11.6)
    ctl.settings = ControlSettings(face_snap_rad=0.0)
    rec = {}
    assert ctl._replan(est, rec, 20.0).startswith("re-plan found no plan")
    assert "face_snap_deg" not in rec
    # beyond the angle: not turned
    ctl, est = _turned_start(30.0)
    assert len(ctl._starts(est)) == 1
    with pytest.raises(InputError):
        ControlSettings(face_snap_rad=1.0)


def test_a_controller_plans_with_the_context_it_is_given():
    """The planning context is passed in (issue 30): the controller's grasp space and its
    re-plans' tables live in the context it was given, not in the process's default one."""
    from vftwin.planner import reuse

    reuse.clear()
    ctx = reuse.PlanningContext()
    ctl = Controller("square_prism/2", context=ctx)
    assert ctl.context is ctx
    assert any(s is ctl.space for s in ctx.spaces.data.values())
    assert not any(s is ctl.space for s in reuse.DEFAULT.spaces.data.values())


def test_the_replanning_budget_counts_search_expansions(plan_doc: dict[str, Any], tmp_path) -> None:
    """The budgets that end re-plans count expansions, not seconds, so a closed-loop trial
    decides the same on a loaded machine as on an idle one: with none left the plan is
    followed (the reason names the expansions); a re-plan adds its expansions to the
    memory, which a memory file carries (and one written before it was recorded reads as 0)."""
    m = measured_from(plan_doc, plan_doc["start"], dd=0.003)
    ctl = Controller.from_plan(
        plan_doc, ControlSettings(position_m=0.001, follow_plan=False, planning_budget_nodes=0)
    )
    d = ctl.next(m)
    assert d.action == "step" and d.record["replanned"] is False
    assert "expansions spent" in d.record["kept_plan"]
    ctl = Controller.from_plan(
        plan_doc, ControlSettings(position_m=0.001, follow_plan=False, refuse_riskier=False)
    )
    assert ctl.settings.planner.node_budget is not None
    assert ctl.next(m).record["replanned"] is True
    spent = ctl.memory.planning_nodes
    assert spent > 0 and ctl.summary()["planning_nodes"] == spent
    path = tmp_path / "memory.json"
    ctl.save_memory(path)
    again = Controller.from_plan(plan_doc)
    again.load_memory(path)
    assert again.memory.planning_nodes == spent
    import json

    doc = json.loads(path.read_text())
    del doc["planning_nodes"]
    path.write_text(json.dumps(doc))
    again.load_memory(path)
    assert again.memory.planning_nodes == 0
    with pytest.raises(InputError):
        ControlSettings(planning_budget_nodes=-1)
