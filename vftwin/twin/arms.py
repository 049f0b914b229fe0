"""Arm drivers: what carries the hand in the twin, one class per arm, in one registry.

A driver loads the hand's body (and its arm's) into a world, says where the palm is, applies a
hand pose target each tick and reports how well it reached its targets. `World` knows nothing
else about arms; `vftwin simulate --arm`, `validate --arm` and the tools take their choices and
help from `ARM_DRIVERS`. Adding an arm is one new subclass of `ArmDriver` decorated with
`@register_arm` (docs/architecture.md):

* `panda` (default): the Panda as a kinematic positioning device (arm.py). Hand targets are
  solved with IK on the Panda, the hand rides on the flange pose the arm reaches through a
  force-limited fixed constraint (the mount).
* `panda-dynamic`: one multibody, Panda and hand, the arm's joint servos simulated (IK + joint
  position control); the most complete model and about 1.6x slower per step.
* `floating`: the hand's base driven directly by the same constraint, no arm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import pybullet as pb

from vftwin.errors import InputError
from vftwin.twin import description as desc
from vftwin.twin.arm import PANDA_BASE, PANDA_REST, KinematicArm, quiet_stdout
from vftwin.twin.grasp_frames import Pose, matrix_from_quat, quat_from_matrix

if TYPE_CHECKING:
    from vftwin.twin.world import World

PANDA_ARM_FORCES = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
# the kinematic arm's shortfall below which the hand takes its target as it is: 10 um, a tenth
# of the Panda's repeatability (the IK stops at 1 um)
REACH_EPS = 1e-5
IK_EVERY = 8  # ticks between IK solutions while the hand target moves (30 Hz at 240 Hz)
# URDF_MERGE_FIXED_LINKS (flange and palm into panda_link7, each pad into its finger) cut the
# arm's step time by about 30 %, but a merged pad's contact points persist with the friction
# they were made with: switching the pad low then had no effect (measured: friction/normal
# 0.70 at "low" 0.05), so the pads stay links of their own
MERGE_LINKS = False
URDF_FLAGS = pb.URDF_USE_INERTIA_FROM_FILE | (pb.URDF_MERGE_FIXED_LINKS if MERGE_LINKS else 0)


class ArmDriver:
    """What carries the hand. Subclasses set `name` and `help` and implement the four methods;
    a driver lives for one world (`World.build` makes a fresh one)."""

    name: ClassVar[str]
    help: ClassVar[str]

    def build(self, world: World, pose: Pose, visuals: bool) -> None:
        """Load the hand (and the arm) into `world` with the palm at `pose`: sets
        `world.hand_id`. `visuals`: something will render (else visual meshes may be left out)."""
        raise NotImplementedError

    def hand_pose(self, world: World) -> Pose:
        """The palm's pose in the world, as the simulation has it now."""
        raise NotImplementedError

    def apply(self, world: World, target: Pose) -> None:
        """Command the arm towards the hand pose `target` (called before every tick)."""
        raise NotImplementedError

    def report(self) -> dict[str, Any] | None:
        """The worst shortfall from the hand targets (JSON-ready), or None if not measured."""
        return None

    def after_step(self, world: World) -> None:
        """Called after every physics tick (e.g. to pose a visual copy of the arm)."""

    def visual_bodies(self) -> list[int]:
        """Visual-only bodies drawn for the arm (the physics never sees them)."""
        return []

    def drawn_points(self, world: World) -> np.ndarray:
        """World positions of the arm's links as drawn (n x 3; none without an arm)."""
        return np.zeros((0, 3))

    def close(self) -> None:
        """Release what the driver holds outside the world."""


ARM_DRIVERS: dict[str, type[ArmDriver]] = {}


def register_arm(cls: type[ArmDriver]) -> type[ArmDriver]:
    """Class decorator: add an arm driver to the registry under its `name`."""
    if cls.name in ARM_DRIVERS and ARM_DRIVERS[cls.name] is not cls:
        raise ValueError(f"an arm named {cls.name!r} is registered already")
    ARM_DRIVERS[cls.name] = cls
    return cls


def arm_names() -> tuple[str, ...]:
    return tuple(ARM_DRIVERS)


def arm_help() -> str:
    """One sentence listing every arm with its help, for the CLI's --arm options."""
    items = [f"{n} ({c.help})" for n, c in ARM_DRIVERS.items()]
    return (", ".join(items[:-1]) + " or " + items[-1]) if len(items) > 1 else "".join(items)


def check_arm(name: str, option: str = "arm") -> str:
    if name not in ARM_DRIVERS:
        raise InputError(f"{option} must be one of {', '.join(ARM_DRIVERS)}, not {name!r}")
    return name


def make_arm(name: str) -> ArmDriver:
    return ARM_DRIVERS[check_arm(name)]()


def link_indices(client: int, body: int) -> dict[str, int]:
    """Joint index by joint name and by "link:" + child link name."""
    names = {}
    for j in range(pb.getNumJoints(body, physicsClientId=client)):
        info = pb.getJointInfo(body, j, physicsClientId=client)
        names[info[1].decode()] = j
        names["link:" + info[12].decode()] = j
    return names


class MountedHand(ArmDriver):
    """The hand alone as a free body, held at its base by a force-limited fixed constraint
    (the mount) whose target is the hand pose (base class of `floating` and `panda`)."""

    def __init__(self) -> None:
        self.constraint = -1
        self._sent: tuple[Pose, Pose | None] | None = None  # Bullet keeps the last target

    def build(self, world: World, pose: Pose, visuals: bool) -> None:
        c = world.client
        path = desc.cached_urdf(desc.hand_urdf(world.hand), "vf_hand")
        with quiet_stdout():
            world.hand_id = pb.loadURDF(str(path), pose.t.tolist(), quat_from_matrix(pose.R),
                                        useFixedBase=False, flags=URDF_FLAGS, physicsClientId=c)
        self.constraint = pb.createConstraint(
            world.hand_id, -1, -1, -1, pb.JOINT_FIXED, (0, 0, 0), (0, 0, 0),
            pose.t.tolist(), childFrameOrientation=quat_from_matrix(pose.R), physicsClientId=c,
        )
        pb.changeConstraint(self.constraint, maxForce=world.params.arm_force, physicsClientId=c)

    def hand_pose(self, world: World) -> Pose:
        pos, q = pb.getBasePositionAndOrientation(world.hand_id, physicsClientId=world.client)
        return Pose(matrix_from_quat(q), np.array(pos))

    def mount_target(self, world: World, target: Pose) -> Pose | None:
        """Where the mount goes instead of `target` (None: the target itself)."""
        return None

    def apply(self, world: World, target: Pose) -> None:
        mount = self.mount_target(world, target)
        if self._sent is not None and self._sent[0] is target and self._sent[1] is mount:
            return  # Bullet keeps the constraint's target
        self._sent = (target, mount)
        goal = target if mount is None else mount * target
        pb.changeConstraint(self.constraint, goal.t.tolist(), quat_from_matrix(goal.R),
                            maxForce=world.params.arm_force, physicsClientId=world.client)


@register_arm
class PandaArm(MountedHand):
    name = "panda"
    help = "hand on the Franka Panda, kinematic arm"

    def __init__(self) -> None:
        super().__init__()
        self.kinematic_arm: KinematicArm | None = None
        self.show = False  # pose the arm's visual copy every tick (something renders)
        self._mount: Pose | None = None  # the arm's shortfall applied to the target
        self._reach_for: Pose | None = None  # the hand target the arm last reached for

    def build(self, world: World, pose: Pose, visuals: bool) -> None:
        super().build(world, pose, visuals)
        self.kinematic_arm = KinematicArm.for_hand(world.hand)
        self.kinematic_arm.reach(pose, iterations=200)
        self.show = visuals
        if visuals:
            self.kinematic_arm.show_in(world.client)

    def mount_target(self, world: World, target: Pose) -> Pose | None:
        # the arm reaches for a moving target (or one it has not got to yet) at the IK rate; in
        # between the hand keeps the arm's last shortfall (none when reached)
        assert self.kinematic_arm is not None
        moved = target is not self._reach_for or self._mount is not None
        if moved and (self._reach_for is None or world.ticks % IK_EVERY == 0):
            got = self.kinematic_arm.reach(target)
            miss = float(np.abs(got.t - target.t).max() + np.abs(got.R - target.R).max())
            self._mount = got * target.inverse() if miss > REACH_EPS else None
            self._reach_for = target
        return self._mount

    def after_step(self, world: World) -> None:
        if self.show and self.kinematic_arm is not None:
            self.kinematic_arm.show_in(world.client)  # the visual copy is posed, not driven

    def report(self) -> dict[str, Any] | None:
        a = self.kinematic_arm
        if a is None:
            return None
        return {"max_error_mm": round(a.max_error_m * 1e3, 4),
                "max_error_deg": round(float(np.degrees(a.max_error_rad)), 4),
                "in_reach": not a.out_of_reach}

    def visual_bodies(self) -> list[int]:
        a = self.kinematic_arm
        return [b for _, b in a._visual_bodies] if a is not None and self.show else []

    def drawn_points(self, world: World) -> np.ndarray:
        c = world.client
        return np.array([pb.getBasePositionAndOrientation(b, physicsClientId=c)[0]
                         for b in self.visual_bodies()]).reshape(-1, 3)

    def close(self) -> None:
        if self.kinematic_arm is not None:
            self.kinematic_arm.release()
            self.kinematic_arm = None


@register_arm
class PandaDynamicArm(ArmDriver):
    name = "panda-dynamic"
    help = "the arm's joint servos simulated too, slower"

    def __init__(self) -> None:
        self.palm_link = -1
        self.palm_offset = Pose(np.eye(3), np.zeros(3))
        self.arm_joints: list[int] = []
        self._target_q: list[float] | None = None
        self._ik_for: Pose | None = None
        self._sent: list[float] | None = None

    def build(self, world: World, pose: Pose, visuals: bool) -> None:
        c = world.client
        text = desc.panda_urdf(world.hand, arm_visuals=visuals)
        path = desc.cached_urdf(text, "panda_vf_hand")
        with quiet_stdout():
            world.hand_id = pb.loadURDF(str(path), PANDA_BASE, (0, 0, 0, 1), useFixedBase=True,
                                        flags=URDF_FLAGS, physicsClientId=c)
        p_off, q_off = desc.fixed_offset(text, desc.PALM_CHAIN)
        self.palm_offset = Pose(matrix_from_quat(q_off), np.array(p_off))
        names = link_indices(c, world.hand_id)
        if "link:" + desc.HAND_LINK in names:
            self.palm_link = names["link:" + desc.HAND_LINK]
            self.palm_offset = Pose(np.eye(3), np.zeros(3))
        else:
            self.palm_link = names["panda_joint7"]  # panda_link7 carries the palm
        self.arm_joints = [names[f"panda_joint{i}"] for i in range(1, 8)]
        for j, q in zip(self.arm_joints, PANDA_REST, strict=True):
            pb.resetJointState(world.hand_id, j, q, physicsClientId=c)
        q = self._ik(world, pose, iterations=1000)
        for j, qi in zip(self.arm_joints, q, strict=True):
            pb.resetJointState(world.hand_id, j, qi, physicsClientId=c)
        self._target_q = list(q)

    def _ik(self, world: World, pose: Pose, iterations: int = 200) -> list[float]:
        link7 = pose * self.palm_offset.inverse()
        q = pb.calculateInverseKinematics(
            world.hand_id, self.palm_link, link7.t.tolist(), quat_from_matrix(link7.R),
            maxNumIterations=iterations, residualThreshold=1e-6, physicsClientId=world.client,
        )
        return list(q[:7])  # the arm joints come first among the movable joints

    def hand_pose(self, world: World) -> Pose:
        st = pb.getLinkState(world.hand_id, self.palm_link, computeForwardKinematics=True,
                             physicsClientId=world.client)
        return Pose(matrix_from_quat(st[5]), np.array(st[4])) * self.palm_offset

    def apply(self, world: World, target: Pose) -> None:
        if self._target_q is None or (target is not self._ik_for
                                      and world.ticks % IK_EVERY == 0):
            self._target_q = self._ik(world, target)
            self._ik_for = target
        if self._sent is self._target_q:
            return
        self._sent = self._target_q
        pb.setJointMotorControlArray(
            world.hand_id, self.arm_joints, pb.POSITION_CONTROL,
            targetPositions=self._target_q, forces=PANDA_ARM_FORCES,
            positionGains=[world.params.arm_kp] * 7, physicsClientId=world.client,
        )

    def drawn_points(self, world: World) -> np.ndarray:
        c = world.client
        return np.array([pb.getLinkState(world.hand_id, j, physicsClientId=c)[4]
                         for j in self.arm_joints]).reshape(-1, 3)


@register_arm
class FloatingHand(MountedHand):
    name = "floating"
    help = "the hand's base driven directly"
