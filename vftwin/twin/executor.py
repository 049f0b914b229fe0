"""The twin's executor API and the start grasp. The core names no primitive.

Every primitive, the built-in nine included, gives the twin its executor through the hook
`vftwin_register_executors` (vftwin/hookspecs.py); the built-in ones live in
`vftwin.plugins_builtin.twin_executors`. An executor is called as `execute(twin, step)` with
`twin` an `Execution` and `step` the plan step as a typed record (`vftwin.schemas.plan.PlanStep`,
attribute access), and reads what to do from the step's command, never from the primitive's
name: `step.pads.left` ("high" | "low"), `step.control.right` ("position" | "torque"),
`step.finger_angles.left` (rad, the joint targets at the end; `.side(s)`, `.by_side()`),
`step.arm` (`motion` "none" | "translate" (`distance`, m) | "pivot" (`angle`, rad) | "custom"),
`step.rotation` (`angle`, rad, or None), `step.slide` (`finger`, `distance`, or None),
`step.params` (a third-party primitive's own data, a plain dict, or None); and `step.index`,
`step.primitive`, `step.after` (the predicted `Snapshot`: `state`, `finger_angles`, ...).

What an executor may command (all through `Execution`; `on_table` records whether the object
rests on the table, kept by `to_air`/`to_table`, and an executor that puts it down sets it):
  * pad friction states: `set_pads(left, right)` ("high" | "low");
  * finger position or torque targets: `command_finger(side, FingerCommand(...))`,
    `drive_fingers(targets, control, duration)`, `hold_fingers()`, `grip_torque(side)`,
    `move_grip_force()`;
  * an actuated palm's width: `drive_palm(width, update)` (the file's speed and force);
  * hand pose targets through the arm: `move_hand(pose or path, duration)`,
    `translate_hand(delta, duration)`, `to_air()`, `to_table()`;
  * time: `run(duration, update)` (update(s), s in [0, 1], before each tick) and `step(n)`.
What it may read: `finger_angle(side)`, `palm_width()`, `joint_limits(side)`, `contacts(side)` and
`table_contacts()` (tactile), `hand_pose()`, `hand_target`, `object_pose()` and
`object_in_hand()` (the object's pose as a vision or tactile sensor gives it),
`object_clearance()`, the geometry `obj`, `hand`, `params`, `ticks`, `time_s`,
`planned_angles` (the plan's `FingerAngles` after the last step), and
`hand_pose_for(snapshot)` (where the hand must be to grasp the sensed object as a plan
`Snapshot` says). It reports through `note(message)`.
Nothing in this API sets the object's pose: the object moves by contact forces only.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vftwin.errors import InputError, PluginError
from vftwin.schemas.plan import FingerAngles, PlanFile, PlanStep, Snapshot
from vftwin.twin.description import FINGER_EFFORT
from vftwin.twin.grasp_frames import (
    SIDES,
    Pose,
    finger_dir,
    joint_origin,
    object_in_hand,
    pad_normal,
    rot_about,
    rotation_axis,
)
from vftwin.twin.mechanisms import grip_estimate, grip_scale
from vftwin.twin.world import FingerCommand, World

__all__ = ["Execution", "FingerCommand", "Pose", "SIDES", "execute_step", "smooth"]

GRASP_OPEN = 0.3  # rad: how far each finger is opened for the approach
TOUCH_N = 0.2  # N: a pad bearing less than this on the object does not hold it
CLOSE_ON_MAX = 0.1  # rad: how far a position finger closes on past its planned angle
CLOSE_ON_PRESS = 0.005  # rad past touching: the pad sinks ~0.5 mm, as under the grip
APPROACH_HEIGHT = 0.03  # m above the grasp pose
SETTLE_S = 0.3
FINGER_SPEED = 0.4  # rad/s: mean speed of a position-controlled finger during a primitive
LEVER_MIN = 0.02  # m: the shortest lever a grip torque is computed with


def smooth(s: float) -> float:
    """Minimum-jerk-like 0..1 profile (zero velocity at both ends)."""
    return s * s * (3.0 - 2.0 * s)


class _WorldValue:
    """A read-only value of the execution's world under the same name (what a robot could
    sense, or the trial's settings), documented where the executor API lists it."""

    def __init__(self, doc: str) -> None:
        self.__doc__ = doc

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, ex: Any, owner: type | None = None) -> Any:
        return self if ex is None else getattr(ex.world, self.name)


@dataclass
class Execution:
    """The executor API: what an executor may command and read (this module's docstring).
    `world` is the twin's internals, for the core's start grasp: executors use the methods."""

    world: World
    plan: PlanFile
    on_table: bool = True
    events: list[str] = field(default_factory=list)
    planned_angles: FingerAngles | None = None  # the plan's finger angles after the last step

    # -- reading: what a robot could sense ------------------------------------------------
    hand = _WorldValue("The hand's dimensions (`Hand`).")
    obj = _WorldValue("The object's model (geometry, faces, mass) as the plan describes it.")
    params = _WorldValue("The trial's `TwinParams` (dt, grip force, noise, ...).")
    ticks = _WorldValue("Simulation ticks so far (int).")
    time_s = _WorldValue("Simulated time so far, s.")

    @property
    def hand_target(self) -> Pose | None:
        """The hand pose the arm is being asked for (None before the first target)."""
        return self.world.hand_target

    def finger_angle(self, side: str) -> float:
        return self.world.finger_angle(side)

    def joint_limits(self, side: str) -> tuple[float, float]:
        """(lower, upper) of `side`'s finger joint, rad."""
        import pybullet as pb

        info = pb.getJointInfo(self.world.hand_id, self.world.joint[side],
                               physicsClientId=self.world.client)
        return float(info[8]), float(info[9])

    def contacts(self, side: str) -> list[tuple[np.ndarray, np.ndarray, float]]:
        """Tactile: (point on the object, normal object -> pad, normal force), world frame."""
        return self.world.contacts(side)

    def table_contacts(self) -> list[Any]:
        return self.world.table_contacts()

    def hand_pose(self) -> Pose:
        return self.world.hand_pose()

    def object_pose(self) -> Pose:
        """The object's world pose as a vision sensor reports it (a copy: read only)."""
        return self.world.object_pose()

    def object_in_hand(self) -> Pose:
        return self.world.object_in_hand()

    def hand_pose_for(self, snapshot: Snapshot, align: str = "left") -> Pose:
        """The hand pose that grasps the object, where it is now (sensed), as `snapshot` (a
        plan snapshot: state and finger angles) says."""
        oh = object_in_hand(self.obj, snapshot, self.hand, align=align)
        return self.object_pose() * oh.inverse()

    def note(self, message: str) -> None:
        """Report something the trial result should show (its `events`)."""
        self.events.append(message)

    # -- commanding: pads, fingers, time ------------------------------------------------
    def set_pads(self, left: str, right: str) -> None:
        self.world.set_pads(left, right)

    def command_finger(self, side: str, cmd: FingerCommand) -> None:
        self.world.command_finger(side, cmd)

    def run(self, duration: float, update: Callable[[float], None] | None = None) -> None:
        self.world.run(duration, update)

    def step(self, n: int = 1) -> None:
        self.world.step(n)

    # -- helpers ------------------------------------------------------------------------

    def lever(self, side: str) -> float:
        """Distance along the finger from its joint to the centre of its contact points."""
        w = self.world
        cts = w.contacts(side)
        hp = w.hand_pose()
        theta = w.finger_angle(side)
        if cts:
            pts = hp.inverse().apply(np.array([p for p, _, _ in cts]))
            return float(np.clip(((pts - joint_origin(side, self.hand)) @ finger_dir(theta)).mean(),
                                 LEVER_MIN, self.hand.finger_length))
        return 0.1

    def grip_torque(
        self, side: str, force: float | None = None, lever: float | None = None
    ) -> float:
        """The joint torque that presses `side`'s pad with `force` (default: the grip force)
        at `lever` along the finger (default: where its contact points are now)."""
        f = self.world.params.grip_force if force is None else force
        f *= grip_scale(self.world.params.grip_droop, self.world.time_s)  # 1 unless drooping
        arm = self.lever(side) if lever is None else lever
        return float(min(f * arm, FINGER_EFFORT))

    def move_grip_force(self) -> float:
        """Grip while both pads are low and the object rests on the table: the friction of the
        two low pads must stay well below the object's weight, or moving up would lift it."""
        p = self.world.params
        mass_scale, mu = p.mass_scale, p.pad_mu_low * p.object_mu
        if p.grip_nominal > 0:  # the controller's estimate: the files' values (mechanisms.py)
            mass_scale, mu = grip_estimate(
                p.grip_nominal, mass_scale, mu, self.hand.mu_low * self.world.obj.friction
            )
        weight = self.world.obj.mass * mass_scale * 9.81
        mu = max(mu, 1e-6)
        return min(p.grip_force, p.move_grip_fraction * weight / (2.0 * mu))

    def noisy(self, theta: float) -> float:
        s = self.world.params.finger_noise
        return theta + (float(self.world.rng.normal(0.0, s)) if s > 0 else 0.0)

    def noisy_offset(self) -> np.ndarray:
        s = self.world.params.arm_noise
        return self.world.rng.normal(0.0, s, 3) if s > 0 else np.zeros(3)

    def hold_fingers(self, torque_side: str = "right") -> None:
        """Pads as they are; one finger holds its angle, the other squeezes."""
        w = self.world
        for side in SIDES:
            if side == torque_side:
                w.command_finger(side, FingerCommand("torque", torque=self.grip_torque(side)))
            else:
                w.command_finger(side, FingerCommand("position", w.finger_angle(side)))

    def drive_fingers(self, targets: dict[str, float], control: dict[str, str], duration: float,
                      torque_force: float | None = None, speed: float = 2.0,
                      torques: dict[str, float] | None = None) -> None:
        """Position fingers move smoothly to their targets; torque fingers keep contact, with
        `torques` (N m) if given, else the grip torque read from the contacts now."""
        w = self.world
        start = {s: w.finger_angle(s) for s in SIDES}
        goal = {s: self.noisy(float(targets[s])) for s in SIDES}
        if torques is None:
            torques = {s: self.grip_torque(s, torque_force) for s in SIDES}

        def update(s: float) -> None:
            k = smooth(s)
            for side in SIDES:
                if control[side] == "torque":
                    w.command_finger(side, FingerCommand("torque", torque=torques[side],
                                                         speed=speed))
                else:
                    th = start[side] + k * (goal[side] - start[side])
                    w.command_finger(side, FingerCommand("position", th))

        w.run(duration, update)

    def palm_width(self) -> float:
        """The palm width (m) now: the actuated palm's joint, or the fixed palm's."""
        return self.world.palm_width()

    def drive_palm(self, width: float, update: Callable[[float], None] | None = None,
                   settle: float = SETTLE_S) -> float:
        """Drive an actuated palm to `width` (m; clamped to the hand file's range) at the
        file's speed and force, calling `update(s)` (s in [0, 1] of the travel time) before
        each tick, then `settle` s more; the twin's hand geometry then follows the width the
        joint reached, which is returned."""
        w = self.world
        drive = w.hand.palm_actuation
        if drive is None:
            raise InputError(f"hand {w.hand.name!r} has no actuated palm: a palm step cannot run")
        w.command_palm(width)
        travel = abs(min(max(width, drive.lo), drive.hi) - w.palm_width()) / drive.speed
        w.run(max(travel, w.params.dt), update)
        if settle > 0:
            w.run(settle)
        w.sync_palm()
        return w.palm_width()

    def move_hand(self, target: Pose | Callable[[float], Pose], duration: float) -> None:
        """Track a hand pose (or a path s -> pose) with the arm."""
        w = self.world
        start = w.hand_target or w.hand_pose()
        off = self.noisy_offset()
        if callable(target):
            path = target
        else:
            end = Pose(target.R, target.t + off)
            path = _interpolate(start, end)

        def update(s: float) -> None:
            w.hand_target = path(smooth(s))

        w.run(duration, update)

    def translate_hand(self, delta: np.ndarray, duration: float) -> None:
        t0 = self.world.hand_target or self.world.hand_pose()
        self.move_hand(Pose(t0.R, t0.t + np.asarray(delta, dtype=float)), duration)

    def object_clearance(self) -> float:
        """Height of the object's lowest point above the table top (z = 0)."""
        op = self.world.object_pose()
        verts = op.apply(self.world.obj.vertices - self.world.obj.centroid)
        return float(verts[:, 2].min())

    def to_air(self) -> None:
        if not self.on_table:
            return
        w = self.world
        w.set_pads("high", "high")
        self.hold_fingers()
        w.run(0.1)
        self.translate_hand(np.array([0, 0, w.params.air_gap]), 0.4)
        w.run(0.1)
        self.on_table = False

    def to_table(self) -> None:
        if self.on_table:
            return
        w = self.world
        w.set_pads("high", "high")
        self.hold_fingers()
        gap = self.object_clearance()
        self.translate_hand(np.array([0, 0, -max(gap - 0.0003, 0.0)]), 0.4)
        w.run(0.15)
        self.on_table = True


def _interpolate(a: Pose, b: Pose) -> Callable[[float], Pose]:
    """Straight line for the position, constant-axis rotation for the orientation."""
    dR = b.R @ a.R.T
    angle = float(np.arccos(np.clip((np.trace(dR) - 1) / 2, -1, 1)))
    if angle < 1e-9:
        return lambda s: Pose(b.R, a.t + s * (b.t - a.t))
    axis = rotation_axis(dR)
    return lambda s: Pose(rot_about(axis, s * angle) @ a.R, a.t + s * (b.t - a.t))


# -- grasp ------------------------------------------------------------------------------
def establish_grasp(ex: Execution, start: Snapshot, grasp: Pose) -> None:
    """From the approach pose above, fingers open: descend to `grasp`, close (left to its
    planned angle, right by torque), so the object is held as the plan's start state says,
    still resting on the table."""
    w = ex.world
    th = _angles(start).by_side()
    w.set_finger_angle("left", th["left"] + GRASP_OPEN)
    w.set_finger_angle("right", th["right"] - GRASP_OPEN)
    for side in SIDES:
        w.command_finger(side, FingerCommand("position", w.finger_angle(side)))
    w.run(0.05)
    ex.move_hand(grasp, 0.3)
    w.set_pads("high", "high")
    ex.drive_fingers({"left": th["left"], "right": th["right"] - GRASP_OPEN},
                     {"left": "position", "right": "position"}, 0.3)
    ex.drive_fingers({"left": th["left"], "right": th["right"]},
                     {"left": "position", "right": "torque"}, 0.8, speed=0.5)
    w.run(0.2)
    _close_onto(ex, "left", start.state.left_face)
    ex.on_table = True
    ex.planned_angles = _angles(start)


def _close_onto(ex: Execution, side: str, face: str) -> None:
    """A position finger that stopped at its planned angle short of the object (the start
    grasp is off by a millimetre: the other pad then wedges the object against the table
    instead of squeezing it against this one) closes on until its pad touches, as a tactile
    close would. Nothing changes when the pad already bears on the object."""
    w = ex.world
    if sum(f for _, _, f in w.contacts(side)) >= TOUCH_N:
        return
    now = w.finger_angle(side)
    closing = -1.0 if side == "left" else 1.0
    far = now + closing * CLOSE_ON_MAX
    lo, hi = (far, now) if side == "left" else (now, far)
    th = touching_angle(ex, side, face, lo, hi) + closing * CLOSE_ON_PRESS
    w.command_finger(side, FingerCommand("position", th))
    w.run(0.3)


def face_lever(ex: Execution, side: str, face: str, theta: float) -> float:
    """How far along `side`'s finger at `theta` the middle of `face`'s overlap with the finger
    lies (m, from its joint; the object as it is now): where that pad bears once it touches."""
    w = ex.world
    verts = w.object_in_hand().apply(w.obj.faces[face].vertices * w.params.size_scale)
    along = (verts - joint_origin(side, w.hand)) @ finger_dir(theta)
    lo, hi = max(float(along.min()), 0.0), min(float(along.max()), w.hand.finger_length)
    return float(np.clip(0.5 * (lo + hi), LEVER_MIN, w.hand.finger_length))


def touching_angle(ex: Execution, side: str, face: str, lo: float, hi: float) -> float:
    """The finger angle at which `side`'s pad just touches `face` of the object as it is now
    (bisection on the face's nearest vertex height above the pad surface)."""
    w = ex.world
    oh = w.object_in_hand()
    verts = oh.apply(w.obj.faces[face].vertices * w.params.size_scale)

    def gap(th: float) -> float:
        j = joint_origin(side, w.hand)
        return float(((verts - j) @ pad_normal(side, th)).min() - w.hand.finger_width)

    # the pad approaches the object as the finger closes (left: angle falls, right: rises)
    a, b = (lo, hi)
    ga = gap(a)
    for _ in range(60):
        m = 0.5 * (a + b)
        if (gap(m) > 0) == (ga > 0):
            a, ga = m, gap(m)
        else:
            b = m
    return 0.5 * (a + b)


def rests_stably(obj: Any, R_ow: np.ndarray, size_scale: float = 1.0) -> bool:
    """Does the object, in world orientation R_ow, stand on the table on a face (its centre
    of mass over its support polygon, 1 mm inside) rather than on an edge or a vertex?"""
    from shapely.geometry import MultiPoint, Point

    v = ((obj.vertices - obj.centroid) * size_scale) @ R_ow.T
    low = v[v[:, 2] < v[:, 2].min() + 1e-4][:, :2]
    if len(low) < 3:
        return False
    hull = MultiPoint([tuple(p) for p in low]).convex_hull
    return bool(hull.area > 0 and hull.buffer(-0.001).contains(Point(0.0, 0.0)))


def handover_grasp(ex: Execution, start: Snapshot) -> None:
    """Start grasp of an object that would not stand on the table in the grasp's orientation
    (a hexagonal prism on an edge): it is placed once, in the air between the pads as a person
    hands it to the hand, the left pad at its planned angle and the right pad just touching;
    from the first tick only the fingers keep it (the right closes by torque)."""
    w = ex.world
    planned = _angles(start)
    th_l = planned.left
    w.set_finger_angle("left", th_l)
    face = start.state.right_face
    lo, hi = _joint_limits(ex, "right")
    th_r = touching_angle(ex, "right", face, lo, planned.right + 0.3)
    w.set_finger_angle("right", th_r)
    w.set_pads("high", "high")
    w.command_finger("left", FingerCommand("position", th_l))
    # the lever from where the pad will bear: before the first tick there are no contact
    # points and `lever` falls back to 0.1 m, which pressed grip_force x 0.1 m / lever (4.6
    # instead of 3 N held 65 mm out) and the soft pads gave way (tests/twin/test_handover_grip)
    lever = face_lever(ex, "right", face, th_r)
    w.command_finger("right", FingerCommand("torque", torque=ex.grip_torque("right", lever=lever)))
    w.run(0.4)
    ex.on_table = False
    ex.planned_angles = planned


def _joint_limits(ex: Execution, side: str) -> tuple[float, float]:
    return ex.joint_limits(side)


def _angles(start: Snapshot) -> FingerAngles:
    if start.finger_angles is None:
        raise InputError("the plan's start snapshot has no finger angles")
    return start.finger_angles


# -- executing a step -------------------------------------------------------------------
def execute_step(ex: Execution, step: PlanStep) -> None:
    """Run `step` (a plan step record) with its primitive's executor."""
    from vftwin.plugins import check_primitives, twin_registry

    prim = step.primitive
    fn = twin_registry().executor_for(prim)
    if fn is None:
        check_primitives([prim])
    try:
        fn.execute(ex, step)
    except (PluginError, KeyboardInterrupt):
        raise
    except Exception as e:
        from vftwin.errors import VftwinError

        if isinstance(e, VftwinError):
            raise
        raise PluginError(f"step {step.index}: the executor of {prim!r} raised "
                          f"{type(e).__name__}: {e}") from e
    ex.planned_angles = step.finger_angles


