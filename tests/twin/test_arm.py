"""The default `panda` arm: the Panda as a kinematic positioning device carrying the hand on a
fixed-constraint mount (vftwin/twin/arm.py)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.twin.handplans import make_plan
from vftwin.model.hand import Hand
from vftwin.model.objects import object_from_spec
from vftwin.twin.arm import REACH_TOL_M, KinematicArm
from vftwin.twin.grasp_frames import Pose, rot_about
from vftwin.twin.params import TwinParams
from vftwin.twin.plan_check import check_plan
from vftwin.twin.trial import grasp_poses, run_trial
from vftwin.twin.world import World

PLAN = make_plan("square_prism", "1", [])
HAND = Hand.from_spec(PLAN["hand_spec"])


def _start_pose() -> Pose:
    obj = object_from_spec(PLAN["object_spec"])
    tp = TwinParams.from_dict(0, PLAN["hand_spec"], None)
    hp, _ = grasp_poses(obj, check_plan(PLAN).start, HAND, tp)
    return hp


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(a @ b.T) - 1) / 2, -1, 1)))


def test_ik_reaches_a_moving_target_within_a_micrometre_and_stays_in_limits() -> None:
    arm = KinematicArm.for_hand(HAND)
    try:
        start = _start_pose()
        got = arm.reach(start, iterations=200)
        assert np.linalg.norm(got.t - start.t) < 1e-6 and _angle(got.R, start.R) < 1e-6
        # a pivot-like motion: 40 deg about the distal axis and 3 cm up, at the IK rate
        for k in range(1, 121):
            s = k / 120
            t = Pose(rot_about(start.R[:, 1], np.radians(40) * s) @ start.R,
                     start.t + np.array([0, 0, 0.03 * s]))
            got = arm.reach(t)
            assert np.all(np.array(arm.q) >= arm.lower) and np.all(np.array(arm.q) <= arm.upper)
        assert np.linalg.norm(got.t - t.t) < 1e-5 and _angle(got.R, t.R) < 1e-5
        assert not arm.out_of_reach
    finally:
        arm.release()


def test_a_target_out_of_reach_is_reported_not_reached() -> None:
    arm = KinematicArm.for_hand(HAND)
    try:
        start = _start_pose()
        arm.reach(start, iterations=200)
        far = Pose(start.R, np.array([1.6, 0.0, 0.3]))  # the Panda reaches ~0.85 m
        got = arm.reach(far, iterations=200)
        assert np.linalg.norm(got.t - far.t) > 0.5
        assert arm.out_of_reach and arm.max_error_m > REACH_TOL_M
        assert np.all(np.array(arm.q) >= arm.lower) and np.all(np.array(arm.q) <= arm.upper)
    finally:
        arm.release()


def test_the_hand_goes_where_the_arm_takes_it() -> None:
    """In the world the hand rides on the arm's reached pose, measured from the hand's body:
    to a reachable target it gets within 1 mm; an unreachable one leaves it where the arm
    stops, and the report says so."""
    obj = object_from_spec(PLAN["object_spec"])
    tp = TwinParams.from_dict(0, PLAN["hand_spec"], None)
    start = _start_pose()
    above = Pose(start.R, start.t + np.array([0, 0, 0.10]))
    w = World.build(obj, PLAN["hand_spec"], tp, "panda", above, Pose(np.eye(3),
                    np.array([0.45, 0.3, 0.02])), visuals=False)
    try:
        target = Pose(above.R, above.t + np.array([0.05, 0.02, 0.03]))
        w.hand_target = target
        w.run(1.0)
        assert np.linalg.norm(w.hand_pose().t - target.t) < 1e-3
        assert w.arm_report()["in_reach"]
        w.hand_target = Pose(above.R, np.array([1.6, 0.0, 0.3]))
        w.run(1.0)
        assert np.linalg.norm(w.hand_pose().t - np.array([1.6, 0.0, 0.3])) > 0.5
        rep = w.arm_report()
        assert not rep["in_reach"] and rep["max_error_mm"] > 500
        assert np.linalg.norm(w.hand_pose().t - w.driver.kinematic_arm.palm_pose().t) < 2e-3
    finally:
        w.close()


@pytest.mark.parametrize("arm", ["panda", "panda-dynamic"])
def test_panda_mount_holds_the_start_grasp(arm: str) -> None:
    res = run_trial(check_plan(make_plan("square_prism", "1", ["move_up"])), arm=arm)
    assert not res["dropped"]
    assert abs(res["steps"][0]["measured"]["fingers"]["left"]["z"] - 0.005) < 1e-3
    assert (res["arm_reach"] is None) == (arm == "panda-dynamic")


def test_panda_trials_are_deterministic_in_one_process() -> None:
    """The kinematic arm is reused between trials of a process (it is reset each time)."""
    plan = check_plan(make_plan("square_prism", "1", ["slide_right_up", "move_up"]))
    a = run_trial(plan, arm="panda", seed=2)
    b = run_trial(plan, arm="panda", seed=2)
    a.pop("wall_time_s")
    b.pop("wall_time_s")
    assert a == b
    assert a["arm_reach"]["in_reach"] and a["arm_reach"]["max_error_mm"] < 0.01


def test_recording_the_arm_does_not_change_the_physics() -> None:
    """The arm's visual copy (posed when something renders) is static, collision-free bodies:
    a trial with a recorder attached measures exactly what one without does."""

    class Recorder:
        def attach(self, world: World) -> None:
            assert world.driver.show

        def finish(self, *args: object) -> None:
            pass

    plan = check_plan(make_plan("square_prism", "1", ["slide_left_up", "move_up"]))
    a = run_trial(plan, arm="panda")
    b = run_trial(plan, arm="panda", recorder=Recorder())
    a.pop("wall_time_s")
    b.pop("wall_time_s")
    assert a == b


def test_a_trial_out_of_the_arms_reach_says_so(monkeypatch: pytest.MonkeyPatch) -> None:
    """Table and object 1.3 m from the Panda's base (it reaches ~0.85 m): the hand cannot get
    to the grasp, the trial fails at the start, and the result says why."""
    import vftwin.twin.trial as trial
    import vftwin.twin.world as world
    from vftwin.cli.twin_cmds import summary_lines

    monkeypatch.setattr(world, "TABLE_CENTRE_XY", (1.3, 0.0))
    monkeypatch.setattr(trial, "HAND_XY", (1.2, 0.0))
    res = run_trial(check_plan(make_plan("square_prism", "1", ["move_up"])), arm="panda")
    assert res["dropped"] and res["drop_step"] == -1
    assert not res["arm_reach"]["in_reach"] and res["arm_reach"]["max_error_mm"] > 100
    assert any("out of the Panda's reach" in e for e in res["events"]), res["events"]
    assert any("ARM OUT OF REACH" in line for line in summary_lines(res))
