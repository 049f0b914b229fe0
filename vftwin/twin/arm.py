"""The Panda as a kinematic positioning device for the hand (the twin's default `panda` arm).

A Panda under its joint position controller tracks its trajectory to well under a millimetre,
and the forces of a held object (a few newtons) do not move it measurably. So the arm's joints
follow the IK solutions of the hand targets exactly, and the hand rides on the flange through a
force-limited fixed constraint (the mount): the hand, its fingers, pads and the object are
simulated, the arm's own dynamics are not. `panda-dynamic` in world.py simulates the arm's
joint servos as well, about 1.6x slower per step (tools/bench_twin.py).

IK and FK run in a kinematics-only PyBullet client that is never stepped, so the arm costs the
physics step nothing; a visual copy is posed in the physics world only when something renders.
What the arm contributes is what a real one would: its reach. When IK cannot reach a hand
target (joint limits, workspace), the hand goes where the arm's solution puts it, and the
shortfall is reported (`max_error_m`, `max_error_rad`).
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import pybullet as pb

from vftwin.model.hand import Hand
from vftwin.twin import description as desc
from vftwin.twin.grasp_frames import Pose, matrix_from_quat, rotation_axis

PANDA_REST = (0.0, 0.3, 0.0, -2.2, 0.0, 2.5, 0.785)
PANDA_BASE = (-0.1, 0.0, 0.0)
LINK7 = 6  # panda_link7 is the child of the 7th revolute joint
REACH_TOL_M = 1e-3  # a target missed by more than this is reported as out of reach
REACH_TOL_RAD = np.radians(1.0)
# m and rad: IK stops when every component of the pose error is below this. (PyBullet reports
# link frames to ~3e-8 m: finite differences of 1e-6 rad are noise, of 1e-4 they match
# calculateJacobian, whose point is in the link frame, at the link origin.)
IK_TOL = 1e-6
DAMPING = 1e-3  # damped least squares (m, rad): keeps steps bounded near singularities


def _rotvec(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle) of a rotation matrix."""
    wx, wy, wz = 0.5 * (R[2, 1] - R[1, 2]), 0.5 * (R[0, 2] - R[2, 0]), 0.5 * (R[1, 0] - R[0, 1])
    s = math.sqrt(wx * wx + wy * wy + wz * wz)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    if s < 1e-12:
        return np.zeros(3) if c > 0 else np.pi * rotation_axis(R)
    k = math.atan2(s, c) / s
    return np.array([wx * k, wy * k, wz * k])


@dataclass
class KinematicArm:
    """IK/FK of the Panda carrying the hand; `mount` is the palm's pose in panda_link7."""

    kin_client: int
    arm_kin: int
    mount: Pose
    joints: list[int]
    lower: np.ndarray
    upper: np.ndarray
    q: list[float] = field(default_factory=lambda: list(PANDA_REST))
    max_error_m: float = 0.0
    max_error_rad: float = 0.0
    hand: Hand | None = None
    in_use: bool = False
    _visual_bodies: list[tuple[int, int]] = field(default_factory=list)
    _visual_client: int = -1  # the physics client holding the visual copy (-1: none yet)

    @classmethod
    def for_hand(cls, hand: Hand) -> KinematicArm:
        """The process's kinematic arm for this hand, reset to the rest pose. Connecting a
        client and loading the arm took 15 ms, 2 % of a trial; a campaign worker reuses it.
        Keyed by the process id too: a forked worker must not share its parent's client."""
        key = (os.getpid(), hand)
        arm = _SHARED.get(key)
        if arm is not None and arm.in_use:  # two worlds at once: the second gets its own
            return cls.build(hand)
        if arm is None or not pb.isConnected(arm.kin_client):
            arm = _SHARED[key] = cls.build(hand)
        arm.in_use = True
        arm.q = list(PANDA_REST)
        arm._set(arm.q)
        arm.max_error_m = arm.max_error_rad = 0.0
        arm._visual_client = -1
        arm._visual_bodies = []
        return arm

    @classmethod
    def build(cls, hand: Hand) -> KinematicArm:
        kin = pb.connect(pb.DIRECT)
        path = desc.cached_urdf(desc.panda_arm_urdf(arm_visuals=False), "panda_arm_kin")
        with quiet_stdout():
            arm = pb.loadURDF(str(path), PANDA_BASE, (0, 0, 0, 1), useFixedBase=True,
                              physicsClientId=kin)
        joints = [j for j in range(pb.getNumJoints(arm, physicsClientId=kin))
                  if pb.getJointInfo(arm, j, physicsClientId=kin)[2] == pb.JOINT_REVOLUTE]
        p_off, q_off = desc.fixed_offset(desc.panda_urdf(hand, arm_visuals=False),
                                         desc.PALM_CHAIN)
        info = [pb.getJointInfo(arm, j, physicsClientId=kin) for j in joints]
        a = cls(kin, arm, Pose(matrix_from_quat(q_off), np.array(p_off)), joints,
                np.array([i[8] for i in info]), np.array([i[9] for i in info]), hand=hand)
        a._set(a.q)
        return a

    def _set(self, q: list[float]) -> None:
        pb.resetJointStatesMultiDof(self.arm_kin, self.joints, [[x] for x in q],
                                    physicsClientId=self.kin_client)

    def palm_pose(self) -> Pose:
        """FK: the palm's world pose for the arm's present joint values."""
        st = pb.getLinkState(self.arm_kin, LINK7, computeForwardKinematics=True,
                             physicsClientId=self.kin_client)
        return Pose(matrix_from_quat(st[5]), np.array(st[4])) * self.mount

    def reach(self, target: Pose, iterations: int = 2) -> Pose:
        """Move the arm to the IK solution for a palm pose and return the palm pose it actually
        reaches; track the worst shortfall.

        Damped least squares on the full 6-D pose error, warm-started from the arm's present
        joints and kept inside the Panda's joint limits. PyBullet's own IK ignores the limits
        and needed ~200 iterations (0.5 ms) for 1e-7 m; from the last solution, 30 ms of hand
        motion earlier, one or two steps reach 1e-6. A target the arm has not reached within
        `iterations` is reached for again at the next IK tick: the arm lags, as a real one
        would, and the hand goes where the arm is."""
        goal = target * self.mount.inverse()  # panda_link7's pose
        q = np.array(self.q, dtype=float)
        for _ in range(iterations):
            st = pb.getLinkState(self.arm_kin, LINK7, computeForwardKinematics=True,
                                 physicsClientId=self.kin_client)
            e = np.concatenate([goal.t - np.array(st[4]),
                                _rotvec(goal.R @ matrix_from_quat(st[5]).T)])
            if float(np.abs(e).max()) < IK_TOL:
                break
            lin, ang = pb.calculateJacobian(self.arm_kin, LINK7, (0.0, 0.0, 0.0), q.tolist(),
                                            [0.0] * 7, [0.0] * 7,
                                            physicsClientId=self.kin_client)
            J = np.vstack([np.asarray(lin), np.asarray(ang)])
            dq = J.T @ np.linalg.solve(J @ J.T + DAMPING**2 * np.eye(6), e)
            q_new = np.clip(q + dq, self.lower, self.upper)
            if float(np.abs(q_new - q).max()) < 1e-10:  # pinned at a limit: as far as it goes
                break
            q = q_new
            self.q = q.tolist()
            self._set(self.q)
        got = self.palm_pose()
        err = float(np.linalg.norm(got.t - target.t))
        ang_err = float(np.linalg.norm(_rotvec(got.R @ target.R.T)))
        self.max_error_m = max(self.max_error_m, err)
        self.max_error_rad = max(self.max_error_rad, ang_err)
        return got

    @property
    def out_of_reach(self) -> bool:
        return self.max_error_m > REACH_TOL_M or self.max_error_rad > REACH_TOL_RAD

    def show_in(self, client: int) -> None:
        """Pose (creating it the first time) a visual copy of the arm in the physics world: one
        static body per link, visual shape only, so nothing about it is simulated (a posed
        multibody copy changed the hand's physics: measured 0.98 vs 0.97 final overlap)."""
        if self._visual_client != client:
            self._visual_client = client
            self._visual_bodies = _visual_links(client, self.arm_kin, self.kin_client)
        for link, body in self._visual_bodies:
            if link < 0:  # the fixed base's link frame (its inertial frame is elsewhere)
                pos, orn = PANDA_BASE, (0.0, 0.0, 0.0, 1.0)
            else:
                st = pb.getLinkState(self.arm_kin, link, computeForwardKinematics=True,
                                     physicsClientId=self.kin_client)
                pos, orn = st[4], st[5]
            pb.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=client)

    def release(self) -> None:
        """The world is done with the arm: the shared one waits for the next, others close."""
        self.in_use = False
        if _SHARED.get((os.getpid(), self.hand)) is not self and pb.isConnected(self.kin_client):
            pb.disconnect(self.kin_client)


_SHARED: dict[tuple[int, Hand], KinematicArm] = {}


def _visual_links(client: int, arm_kin: int, kin_client: int) -> list[tuple[int, int]]:
    """(link index in the kinematic arm, static visual body in `client`) for every visual
    element of the Panda's URDF."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(desc.panda_arm_urdf(arm_visuals=True).split("?>", 1)[-1])
    index = {pb.getJointInfo(arm_kin, j, physicsClientId=kin_client)[12].decode(): j
             for j in range(pb.getNumJoints(arm_kin, physicsClientId=kin_client))}
    out = []
    for link in root.iter("link"):
        for vis in link.findall("visual"):
            mesh = vis.find("geometry/mesh")
            if mesh is None:
                continue
            org = vis.find("origin")
            xyz = [float(x) for x in ((org.get("xyz") if org is not None else None)
                                      or "0 0 0").split()]
            rpy = [float(x) for x in ((org.get("rpy") if org is not None else None)
                                      or "0 0 0").split()]
            color = vis.find("material/color")
            rgba = ([float(x) for x in color.get("rgba", "1 1 1 1").split()]
                    if color is not None else [0.9, 0.9, 0.9, 1.0])
            with quiet_stdout():
                shape = pb.createVisualShape(
                    pb.GEOM_MESH, fileName=mesh.get("filename"), rgbaColor=rgba,
                    visualFramePosition=xyz,
                    visualFrameOrientation=pb.getQuaternionFromEuler(rpy),
                    physicsClientId=client)
            body = pb.createMultiBody(0, -1, shape, physicsClientId=client)
            out.append((index.get(str(link.get("name")), -1), body))
    return out


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Bullet prints its link merging to the C-level stdout; keep it off ours (`--json`)."""
    import sys

    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)
