"""The actuated palm's prismatic joint follows the hand file (issue 33), measured in the twin."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from vftwin.model.catalog import shipped_catalog
from vftwin.model.hand import load_hand
from vftwin.model.objects import load_object_file
from vftwin.twin import description as desc
from vftwin.twin.grasp_frames import Pose
from vftwin.twin.params import TwinParams
from vftwin.twin.world import World

WIDTH_TOL = 5e-4  # m: the drive's position error at rest


@pytest.fixture()
def world():
    hand = load_hand("reference_actuated_palm")
    obj = load_object_file(shipped_catalog() / "square_prism" / "object.json")
    tp = TwinParams.from_dict(0, hand, None, object_mu=obj.friction)
    # the hand in the air, the object on the table away from it: nothing touches the fingers
    hand_pose = Pose(np.eye(3), np.array([0.4, 0.0, 0.3]))
    obj_pose = Pose(np.eye(3), np.array([0.6, 0.2, 0.05]))
    w = World.build(obj, hand.spec, tp, "floating", hand_pose, obj_pose, visuals=False)
    yield w
    w.close()


def right_joint_in_hand(w: World) -> np.ndarray:
    """Where the right finger's joint axis is, in the hand frame (from Bullet's link state)."""
    names = {
        pb.getJointInfo(w.hand_id, j, physicsClientId=w.client)[1].decode(): j
        for j in range(pb.getNumJoints(w.hand_id, physicsClientId=w.client))
    }
    st = pb.getLinkState(
        w.hand_id, names[desc.RIGHT_JOINT], computeForwardKinematics=True, physicsClientId=w.client
    )
    return w.hand_pose().inverse().apply(np.array([st[4]]))[0]


def test_palm_joint_starts_at_the_file_width_and_reaches_its_targets(world: World) -> None:
    w = world
    drive = w.hand.palm_actuation
    assert drive is not None and w.palm_joint >= 0
    info = pb.getJointInfo(w.hand_id, w.palm_joint, physicsClientId=w.client)
    assert info[2] == pb.JOINT_PRISMATIC
    assert (info[8], info[9], info[10], info[11]) == pytest.approx(
        (drive.lo, drive.hi, drive.force, drive.speed)
    )
    w.step(60)
    assert w.palm_width() == pytest.approx(0.06, abs=WIDTH_TOL)
    assert right_joint_in_hand(w)[:2] == pytest.approx([0.06, 0.0], abs=WIDTH_TOL)

    # widen to 90 mm: after half the travel time (30 mm at 10 mm/s) the carriage is about
    # half way, never ahead of the speed limit; then it arrives and holds
    w.command_palm(0.09)
    t0 = w.time_s
    w.run(1.5)
    half = w.palm_width()
    assert half <= 0.06 + drive.speed * (w.time_s - t0) + WIDTH_TOL
    assert half == pytest.approx(0.075, abs=0.003)
    w.run(2.0)
    assert w.palm_width() == pytest.approx(0.09, abs=WIDTH_TOL)
    w.sync_palm()
    assert w.hand.palm_width == pytest.approx(0.09, abs=WIDTH_TOL)
    assert right_joint_in_hand(w)[0] == pytest.approx(w.hand.palm_width, abs=WIDTH_TOL)


@pytest.mark.parametrize(("target", "end"), [(0.2, 0.09), (0.0, 0.03)])
def test_palm_targets_outside_the_range_stop_at_its_ends(
    world: World, target: float, end: float
) -> None:
    world.command_palm(target)
    world.run(7.0)
    assert world.palm_width() == pytest.approx(end, abs=WIDTH_TOL)
