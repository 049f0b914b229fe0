from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pybullet as pb

from vftwin.model.hand import Hand
from vftwin.twin import description as desc

HAND = json.loads((Path(__file__).resolve().parents[2] / "vftwin/data/hands/reference.json")
                  .read_text())


def test_every_link_has_an_inertial_and_fingers_have_limits() -> None:
    h = Hand.from_spec(HAND)
    for text in (desc.hand_urdf(h), desc.panda_urdf(h)):
        root = ET.fromstring(text.split("?>", 1)[-1])
        for link in root.iter("link"):
            assert link.find("inertial") is not None, link.get("name")
        for j in root.iter("joint"):
            if j.get("name") in (desc.LEFT_JOINT, desc.RIGHT_JOINT):
                lim = j.find("limit")
                assert lim is not None and float(lim.get("effort")) > 0
    assert 'name="panda_hand"' not in desc.panda_urdf(h)


def test_shipped_reference_urdf_is_current() -> None:
    shipped = Path(__file__).resolve().parents[2] / "urdf" / "vf_hand.urdf"
    assert shipped.read_text() == desc.hand_urdf(Hand.from_spec(HAND))


def test_finger_angle_is_the_joint_value() -> None:
    h = Hand.from_spec(HAND)
    c = pb.connect(pb.DIRECT)
    try:
        rid = pb.loadURDF(str(desc.cached_urdf(desc.hand_urdf(h), "vf_hand")), physicsClientId=c)
        j = {pb.getJointInfo(rid, i, physicsClientId=c)[1].decode(): i
             for i in range(pb.getNumJoints(rid, physicsClientId=c))}
        pb.resetJointState(rid, j[desc.RIGHT_JOINT], 1.2, physicsClientId=c)
        st = pb.getLinkState(rid, j[desc.RIGHT_JOINT], computeForwardKinematics=True,
                             physicsClientId=c)
        assert abs(st[4][0] - h.palm_width) < 1e-7  # right joint at (palm_width, 0, 0)
        m = pb.getMatrixFromQuaternion(st[5])
        assert abs(m[0] - 0.36235775) < 1e-6  # finger x axis = (cos 1.2, sin 1.2, 0)
    finally:
        pb.disconnect(c)
