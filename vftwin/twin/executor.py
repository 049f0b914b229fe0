"""Executing a plan's steps through physics: grasp, lift/lower, and one executor per primitive.

Each executor sends only controller commands (pad states, finger targets or torques, hand pose
targets); the object follows from contact, gravity and the table. Adding a primitive means
adding one function to EXECUTORS.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vftwin.errors import InputError
from vftwin.twin.description import FINGER_EFFORT
from vftwin.twin.grasp_frames import (
    SIDES,
    Pose,
    finger_dir,
    joint_origin,
    pad_normal,
    rot_about,
    rotation_axis,
)
from vftwin.twin.rolling import cross_section, roll_path
from vftwin.twin.world import FingerCommand, World

GRASP_OPEN = 0.3  # rad: how far each finger is opened for the approach
APPROACH_HEIGHT = 0.03  # m above the grasp pose
SETTLE_S = 0.3
FINGER_SPEED = 0.4  # rad/s: mean speed of a position-controlled finger during a primitive


def smooth(s: float) -> float:
    """Minimum-jerk-like 0..1 profile (zero velocity at both ends)."""
    return s * s * (3.0 - 2.0 * s)


@dataclass
class Execution:
    world: World
    plan: dict[str, Any]
    on_table: bool = True
    events: list[str] = field(default_factory=list)
    planned_angles: dict[str, float] | None = None  # the plan's finger angles after the last step

    # -- helpers ------------------------------------------------------------------------
    @property
    def hand(self) -> Any:
        return self.world.hand

    def lever(self, side: str) -> float:
        """Distance along the finger from its joint to the centre of its contact points."""
        w = self.world
        cts = w.contacts(side)
        hp = w.hand_pose()
        theta = w.finger_angle(side)
        if cts:
            pts = hp.inverse().apply(np.array([p for p, _, _ in cts]))
            return float(np.clip(((pts - joint_origin(side, self.hand)) @ finger_dir(theta)).mean(),
                                 0.02, self.hand.finger_length))
        return 0.1

    def grip_torque(self, side: str, force: float | None = None) -> float:
        f = self.world.params.grip_force if force is None else force
        return float(min(f * self.lever(side), FINGER_EFFORT))

    def move_grip_force(self) -> float:
        """Grip while both pads are low and the object rests on the table: the friction of the
        two low pads must stay well below the object's weight, or moving up would lift it."""
        p = self.world.params
        weight = self.world.obj.mass * p.mass_scale * 9.81
        mu = max(p.pad_mu_low * p.object_mu, 1e-6)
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
                      torque_force: float | None = None, speed: float = 2.0) -> None:
        """Position fingers move smoothly to their targets; torque fingers keep contact."""
        w = self.world
        start = {s: w.finger_angle(s) for s in SIDES}
        goal = {s: self.noisy(float(targets[s])) for s in SIDES}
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
def establish_grasp(ex: Execution, start: dict[str, Any], grasp: Pose) -> None:
    """From the approach pose above, fingers open: descend to `grasp`, close (left to its
    planned angle, right by torque), so the object is held as the plan's start state says,
    still resting on the table."""
    w = ex.world
    th = {s: float(start["finger_angles"][s]) for s in SIDES}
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
    ex.on_table = True
    ex.planned_angles = dict(th)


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


def handover_grasp(ex: Execution, start: dict[str, Any]) -> None:
    """Start grasp of an object that would not stand on the table in the grasp's orientation
    (a hexagonal prism on an edge): it is placed once, in the air between the pads as a person
    hands it to the hand, the left pad at its planned angle and the right pad just touching;
    from the first tick only the fingers hold it (the right closes by torque)."""
    w = ex.world
    th_l = float(start["finger_angles"]["left"])
    w.set_finger_angle("left", th_l)
    face = str(start["state"]["right_face"])
    lo, hi = _joint_limits(ex, "right")
    th_r = touching_angle(ex, "right", face, lo, float(start["finger_angles"]["right"]) + 0.3)
    w.set_finger_angle("right", th_r)
    w.set_pads("high", "high")
    w.command_finger("left", FingerCommand("position", th_l))
    w.command_finger("right", FingerCommand("torque", torque=ex.grip_torque("right")))
    w.run(0.4)
    ex.on_table = False
    ex.planned_angles = {"left": th_l, "right": float(start["finger_angles"]["right"])}


# -- primitives -------------------------------------------------------------------------
def _in_hand(ex: Execution, step: dict[str, Any], duration: float) -> None:
    ex.to_air()
    w = ex.world
    swing = max(abs(float(step["finger_angles"][s]) - w.finger_angle(s)) for s in SIDES)
    duration = max(duration, swing / FINGER_SPEED)
    pads = step["pads"]
    ctrl = step["control"]
    w.set_pads(pads["left"], pads["right"])
    ex.drive_fingers(step["finger_angles"], ctrl, duration)
    w.run(SETTLE_S)


def slide(ex: Execution, step: dict[str, Any]) -> None:
    """The plan's finger-angle change of this step, applied to the angles the fingers have
    now: a slide is a step of `resolution` along the low pad from wherever the grasp is, so
    an earlier disagreement with the plan (a rotation that ends elsewhere) is not turned into
    a jump by an absolute target."""
    w = ex.world
    prev = ex.planned_angles or step["finger_angles"]
    targets = {s: w.finger_angle(s) + float(step["finger_angles"][s]) - float(prev[s])
               for s in SIDES}
    _in_hand(ex, dict(step, finger_angles=targets), 0.6)


ROLL_OVERSHOOT = np.radians(20.0)  # how far past the nominal end the rolling may continue
FLAT_TOL_DEG = 1.5  # the new face is flat on the position pad within this angle
CHECK_EVERY = 12  # ticks between contact checks while rolling (20 Hz at 240 Hz)


def _flat_on(ex: Execution, side: str, face: str) -> bool:
    """Is `face` of the object lying flat on `side`'s pad (tactile check: the pad touches it
    and its normal is antiparallel to the pad's within FLAT_TOL_DEG)?"""
    w = ex.world
    cts = w.contacts(side)
    if not cts:
        return False
    oh = w.object_in_hand()
    n = oh.R @ w.obj.faces[face].normal
    p = pad_normal(side, w.finger_angle(side))
    return bool(float(n @ -p) >= np.cos(np.radians(FLAT_TOL_DEG)))


def rotate(ex: Execution, step: dict[str, Any]) -> None:
    """Roll the object about its corners (rolling.py): the position finger follows the
    four-bar path from the grasp as it is now, the torque finger keeps contact, both pads
    high; the rolling ends when the new face lies flat on the position pad (checked by
    contact) or the path, continued by ROLL_OVERSHOOT, runs out."""
    ex.to_air()
    w = ex.world
    ccw = step["primitive"] == "rotate_ccw"
    pos, tq = ("right", "left") if ccw else ("left", "right")
    new_face = str(step["after"]["state"][f"{pos}_face"])
    w.set_pads("high", "high")
    oh = w.object_in_hand()
    verts = (w.obj.vertices - w.obj.centroid) * w.params.size_scale
    theta = {s: w.finger_angle(s) for s in SIDES}
    path = roll_path(w.hand, cross_section(verts, oh), theta, ccw,
                     oh.R @ w.obj.faces[new_face].normal, overshoot=ROLL_OVERSHOOT)
    if path is None:
        ex.events.append(f"step {step.get('index')}: no rolling path, driving to plan angles")
        _in_hand(ex, step, 1.5)
        return
    lo, hi = _joint_limits(ex, pos)
    torque = ex.grip_torque(tq)
    swing = abs(path.theta_at(path.psi_end) - theta[pos])
    duration = max(1.5, swing / FINGER_SPEED)
    state = {"psi": 0.0, "done": False}
    rate = path.psi_end / duration  # rad/s of relative rotation, for the continuation

    def command(psi: float) -> None:
        th = float(np.clip(path.theta_at(psi), lo, hi))
        w.command_finger(pos, FingerCommand("position", th))
        w.command_finger(tq, FingerCommand("torque", torque=torque))

    def update(s: float) -> None:
        if not state["done"]:
            if w.ticks % CHECK_EVERY == 0 and s > 0.5 and _flat_on(ex, pos, new_face):
                state["done"] = True
            else:
                state["psi"] = smooth(s) * path.psi_end
        command(state["psi"])

    w.run(duration, update)
    psi_max = path.psi_end + ROLL_OVERSHOOT
    while not state["done"] and state["psi"] < psi_max - 1e-9:
        if _flat_on(ex, pos, new_face):
            break
        state["psi"] = min(psi_max, state["psi"] + rate * CHECK_EVERY * w.params.dt * 0.5)
        command(state["psi"])
        w.step(CHECK_EVERY)
    w.command_finger(pos, FingerCommand("position", w.finger_angle(pos)))
    w.run(SETTLE_S)
    if not _flat_on(ex, pos, new_face):
        th = w.finger_angle(pos)
        why = (f"the {pos} finger stopped at its joint limit ({th:.3f} rad)"
               if min(abs(th - lo), abs(th - hi)) < 2e-3 else "the roll ran out")
        ex.events.append(f"step {step.get('index')}: {step['primitive']} ended with face "
                         f"{new_face} {_off_flat_deg(ex, pos, new_face):.1f} deg off flat on "
                         f"the {pos} pad: {why}")


def _off_flat_deg(ex: Execution, side: str, face: str) -> float:
    w = ex.world
    n = w.object_in_hand().R @ w.obj.faces[face].normal
    p = pad_normal(side, w.finger_angle(side))
    return float(np.degrees(np.arccos(np.clip(float(n @ -p), -1.0, 1.0))))


def _joint_limits(ex: Execution, side: str) -> tuple[float, float]:
    import pybullet as pb

    info = pb.getJointInfo(ex.world.hand_id, ex.world.joint[side],
                           physicsClientId=ex.world.client)
    return float(info[8]), float(info[9])


def hold(ex: Execution, step: dict[str, Any]) -> None:
    ex.world.set_pads("high", "high")
    ex.drive_fingers(step["finger_angles"], {"left": "position", "right": "position"}, 0.3)


def move(ex: Execution, step: dict[str, Any]) -> None:
    """Both pads low, object on the table, the arm moves the hand along n_h.

    Both fingers are position-controlled in the plan; the twin holds the left at its angle
    and runs the right as a current-limited servo so that the squeeze is the move grip."""
    ex.to_table()
    w = ex.world
    arm = step.get("arm", {})
    dist = abs(float(arm.get("distance", w.params.extra.get("resolution", 0.005))))
    sign = 1.0 if step["primitive"] == "move_up" else -1.0
    force = ex.move_grip_force()
    # the left servo holds its angle, the right one is current-limited just inside the object:
    # the grasp geometry stays, only the squeeze drops to the move grip
    w.command_finger("left", FingerCommand("position", w.finger_angle("left")))
    w.command_finger("right", FingerCommand("torque", torque=ex.grip_torque("right", force)))
    w.run(0.05)
    w.set_pads("low", "low")
    w.run(0.1)
    n_h = w.hand_pose().R[:, 2]
    ex.translate_hand(sign * dist * n_h, 0.5)
    w.run(SETTLE_S)
    w.set_pads("high", "high")
    ex.hold_fingers()
    w.run(0.1)


EXECUTORS: dict[str, Callable[[Execution, dict[str, Any]], None]] = {
    "slide_left_up": slide,
    "slide_left_down": slide,
    "slide_right_up": slide,
    "slide_right_down": slide,
    "rotate_cw": rotate,
    "rotate_ccw": rotate,
    "move_up": move,
    "move_down": move,
    "hold": hold,
}


def execute_step(ex: Execution, step: dict[str, Any]) -> None:
    prim = step.get("primitive")
    fn = EXECUTORS.get(str(prim))
    if fn is None:
        raise InputError(f"step {step.get('index')}: the twin has no executor for primitive "
                         f"{prim!r} (known: {', '.join(sorted(EXECUTORS))})")
    fn(ex, step)
    ex.planned_angles = {s: float(step["finger_angles"][s]) for s in SIDES}


# -- pivot ------------------------------------------------------------------------------
PIVOT_TILT = np.radians(20.0)  # stage 1: hand and object tilted together onto an edge
PRESS_STEP = 0.0005  # m: how much the arc is lowered per check while the table is lost
PRESS_MAX = 0.01


def _contact_centre(ex: Execution) -> np.ndarray:
    pts = [p for side in SIDES for p, _, _ in ex.world.contacts(side)]
    if not pts:
        raise InputError("pivot: the object is not in contact with the pads")
    return np.mean(np.array(pts), axis=0)


def pivot(ex: Execution, step: dict[str, Any]) -> None:
    """Two stages (the paper's): pads high, hand and object tilt together about the contact
    normal until the object stands on an edge on the table; pads low, the hand follows an arc
    that lays the object back on the table about that edge while the hand keeps turning about
    the contact normal, so that the object ends turned relative to the pads by the planned
    angle. The hand's final orientation is the one the plan's after-state asks for, with the
    object resting where it stood; the arc turns the palm upward (fingers end pointing down).
    """
    w = ex.world
    after = step["after"]["state"]
    ex.to_air()
    op = w.object_pose()
    hp0 = w.hand_pose()
    y1 = op.R @ np.asarray(after["distal"], dtype=float)
    z1 = op.R @ np.asarray(after["hand_normal"], dtype=float)
    R_final = np.column_stack([np.cross(y1, z1), y1, z1])
    dR = R_final @ hp0.R.T
    ang = float(np.arccos(np.clip((np.trace(dR) - 1) / 2, -1, 1)))
    axis = rotation_axis(dR)
    c0 = _contact_centre(ex)
    tilt = PIVOT_TILT
    # stage 1, pads high: hand + object turn by `tilt` about the contact axis, then come down
    # until the object's lowest edge meets the table
    w.set_pads("high", "high")
    ex.hold_fingers()
    t0 = w.hand_target or hp0

    def turned(angle: float, centre: np.ndarray, target: np.ndarray, base: Pose) -> Pose:
        R = rot_about(axis, angle)
        return Pose(R @ base.R, target + R @ (base.t - centre))

    ex.move_hand(turned(tilt, c0, c0, t0), 0.8)
    w.run(0.1)
    gap = ex.object_clearance()
    ex.translate_hand(np.array([0.0, 0.0, -max(gap - 0.0003, 0.0)]), 0.4)
    w.run(0.1)
    ex.on_table = True
    # pivot edge: the object's lowest points now
    op1 = w.object_pose()
    verts = op1.apply(w.obj.vertices - w.obj.centroid)
    low = verts[verts[:, 2] < verts[:, 2].min() + 1e-3]
    edge = low.mean(axis=0)
    c1 = _contact_centre(ex)
    t1 = w.hand_target or w.hand_pose()
    # stage 2, pads low: the contact centre rides the arc about the edge (object back to flat)
    # while the hand turns on to its final orientation
    force = ex.move_grip_force()
    w.command_finger("left", FingerCommand("position", w.finger_angle("left")))
    w.command_finger("right", FingerCommand("torque", torque=ex.grip_torque("right", force)))
    w.set_pads("low", "low")
    w.run(0.1)

    press = {"dz": 0.0}

    def arc(s: float) -> Pose:
        # guarded against the table (a wrist force sensor's job): while the object has lost
        # the table, the path is lowered step by step until it bears on it again, so that
        # its weight stays on the table and not on the low pads
        if w.ticks % CHECK_EVERY == 0 and not w.table_contacts():
            press["dz"] = min(press["dz"] + PRESS_STEP, PRESS_MAX)
        c = edge + rot_about(axis, -tilt * s) @ (c1 - edge)
        p = turned((ang - tilt) * s, c1, c, t1)
        return Pose(p.R, p.t - np.array([0.0, 0.0, press["dz"]]))

    ex.move_hand(arc, 3.0)
    ex.events.append(f"pivot: arc lowered {press['dz'] * 1e3:.1f} mm to keep the table")
    w.run(SETTLE_S)
    w.set_pads("high", "high")
    ex.hold_fingers()
    w.run(0.2)


EXECUTORS["pivot"] = pivot
