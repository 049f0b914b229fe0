"""The twin's executors of the nine built-in primitives. Each primitive's module registers its
executor by path ("vftwin.plugins_builtin.twin_executors:slide") through the same hook as a
third-party primitive's (`vftwin_register_executors`), beside its model and its cost.

Each one sends only controller commands through the executor API (`Execution`: pad states,
finger targets or torques, hand pose targets) and reads its direction from the step's command
(a `PlanStep` record: `step.rotation.angle`'s sign, `step.arm.distance`'s sign), never from the
primitive's name; the object
follows from contact, gravity and the table.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from vftwin.errors import InputError
from vftwin.schemas.plan import PlanStep, Snapshot, StepCommand, Translate
from vftwin.twin.executor import FINGER_SPEED, SETTLE_S, Execution, FingerCommand, smooth
from vftwin.twin.grasp_frames import SIDES, Pose, pad_normal, rot_about, rotation_axis
from vftwin.twin.rolling import contact_height, cross_section, roll_path
from vftwin.twin.shapes import object_shape


def _turns_ccw(step: StepCommand) -> bool:
    """A rotation's direction from its command: the signed angle about the hand normal (ccw
    positive), or, without one, which finger is torque-controlled (the left, for ccw)."""
    if step.rotation is not None and step.rotation.angle != 0.0:
        return step.rotation.angle > 0.0
    return step.control.left == "torque"


def _in_hand(ex: Execution, step: StepCommand, duration: float,
             targets: dict[str, float] | None = None) -> None:
    """Pads as `step` says, fingers driven to `targets` (default: the step's finger angles)
    by its control modes, in the air."""
    ex.to_air()
    w = ex
    goal = targets if targets is not None else step.finger_angles.by_side()
    swing = max(abs(goal[s] - w.finger_angle(s)) for s in SIDES)
    duration = max(duration, swing / FINGER_SPEED)
    # the grip torque is read from the contacts before the pads switch: a pad switch drops
    # the object's contact points until the next tick, and the lever read then was the 0.1 m
    # default, 2.5 x the grip at a 40 mm lever (issue 9, docs/slide_twin.md)
    torques = {s: ex.grip_torque(s) for s in SIDES}
    w.set_pads(step.pads.left, step.pads.right)
    ex.drive_fingers(goal, step.control.by_side(), duration, torques=torques)
    w.run(SETTLE_S)


SLIDE_S = 0.6  # s: the shortest slide


def slide(ex: Execution, step: PlanStep) -> None:
    """The plan's finger-angle change of this step, applied to the angles the fingers have
    now: a slide is a step of `resolution` along the low pad from wherever the grasp is, so
    an earlier disagreement with the plan (a rotation that ends elsewhere) is not turned into
    a jump by an absolute target."""
    w = ex
    prev = ex.planned_angles or step.finger_angles
    targets = {s: w.finger_angle(s) + step.finger_angles.side(s) - prev.side(s) for s in SIDES}
    _in_hand(ex, step, SLIDE_S, targets)


ROLL_OVERSHOOT = np.radians(20.0)  # how far past the nominal end the rolling may continue
CHECK_EVERY = 12  # ticks between contact checks while rolling (20 Hz at 240 Hz)
SEAT_S = 0.25  # s: the new face stays flat this long before the roll ends
SEAT_MAX_S = 3.0  # s: the longest the roll goes on after its nominal duration
# the continuation stops once the object has twisted this much further out of the hand plane
# than at the end of the nominal roll: it no longer rolls, it turns about the grasp axis
# (measured on rectangular_prism_curved/3: 3 -> 19 deg while the fingers went on 0.15 rad and
# the face came no nearer flat; the slide after it dropped the object)
SEAT_TWIST_DEG = 3.0
# The seating (after the flat check, until the face lies within `roll_seat_tol_deg`) never
# drives the position finger into the last `roll_end_margin` (the hand file's physics block,
# 0.05 rad: no planned roll of the physics model ends nearer a stop) of its travel toward its
# stop: a robot keeps its seating nudges off a hard stop, where the servo no longer
# regulates, and the slide after the roll steers that finger by the plan's change from where
# it is. Measured on rectangular_prism_large/1, the paper model's plan (its landing 8.8 mm off
# rolling without slip, docs/model.md): the roll came flat with the left finger 0.020 rad
# short of its stop at 2.37 rad; seated on to 0.5 deg it ended 0.002 short, the slide after
# it pinned it at the stop and twisted the object 10 deg on the pad, and the next slide
# dropped it, in 6 of 6 runs (docs/slide_twin.md)


def _to_flat_deg(ex: Execution, side: str, face: str, ccw: bool) -> float:
    """How much further (deg, in the hand plane, in the rotation's sense) `face` has to turn
    to lie flat on `side`'s pad: < 0 once it has turned past flat. In the plane, not in 3-D:
    the roll turns the object about the hand normal only, and an object tilted a degree or
    two about the finger (a grasp near its end) never comes within `roll_flat_tol_deg` in 3-D
    (measured: the small prism's face 4 passed 2.3 deg from flat and was rolled 21 deg on)."""
    w = ex
    n = w.object_in_hand().R @ w.obj.faces[face].normal
    p = -pad_normal(side, w.finger_angle(side))
    turn = float(np.arctan2(n[0] * p[1] - n[1] * p[0], n[0] * p[0] + n[1] * p[1]))
    return float(np.degrees(turn if ccw else -turn))


def _flat_on(ex: Execution, side: str, face: str, ccw: bool) -> bool:
    """Has `face` come down flat on `side`'s pad (tactile check: the pad touches the object
    and the face lies within the twin parameter `roll_flat_tol_deg` (vftwin/twin/params.py) of
    flat in the hand plane, or has turned past it)?"""
    if not ex.contacts(side):
        return False
    return _to_flat_deg(ex, side, face, ccw) <= ex.params.roll_flat_tol_deg


def _seated_on(ex: Execution, side: str, face: str, ccw: bool, at_stop: Callable[[], bool]
               ) -> bool:
    """Is `face` seated on `side`'s pad: flat (`_flat_on`) and within the twin parameter
    `roll_seat_tol_deg` of flat, or flat with the finger as close to its stop as the seating
    may take it (`at_stop`: within the hand's `roll_end_margin`)? A face that came flat at
    `roll_flat_tol_deg` rests on one end of the soft pad (measured: 1.2 deg off with all 4-10
    contact points bearing, still); the slide after the roll seats it and moves that pad's
    contact 0.6-1 mm beyond its step (docs/slide_twin.md)."""
    if not _flat_on(ex, side, face, ccw):
        return False
    return _to_flat_deg(ex, side, face, ccw) <= ex.params.roll_seat_tol_deg or at_stop()


def _twist_deg(ex: Execution, start: Pose) -> float:
    """How far (deg) the object has turned out of the hand plane since `start` (its pose in
    the hand then): the angle between the hand normal and where the object has taken the
    direction that lay along it."""
    R = ex.object_in_hand().R @ start.R.T
    return float(np.degrees(np.arccos(np.clip(R[2, 2], -1.0, 1.0))))


def _seat(ex: Execution, flat: Callable[[], bool], command: Callable[[float], None],
          psi: float, psi_max: float, dpsi: float, start: Pose | None = None) -> str | None:
    """Continue the roll under tactile feedback until the new face has stayed flat on the
    position pad for SEAT_S: while it is not flat, the position finger goes on along the path
    by `dpsi` per check, up to `psi_max`; while it is, the finger holds. Bounded by psi_max
    and SEAT_MAX_S. A face that comes flat and is then turned back by the torque finger's
    push (measured on the curved prism's plan 3: 7 deg back within 0.6 s of the stop) is
    rolled on again instead of being left short. It stops going on (and says why) once the
    object has twisted SEAT_TWIST_DEG further out of the hand plane than at `start`."""
    w = ex
    held, t_end = 0.0, w.time_s + SEAT_MAX_S
    tick = CHECK_EVERY * w.params.dt
    base = _twist_deg(ex, start) if start is not None else 0.0
    while held < SEAT_S - 1e-9 and w.time_s < t_end:
        if flat():
            held += tick
        else:
            held = 0.0
            if psi >= psi_max - 1e-9:
                return None
            twist = _twist_deg(ex, start) - base if start is not None else 0.0
            if twist > SEAT_TWIST_DEG:
                return (f"the object twisted {twist:.1f} deg out of the hand plane instead "
                        "of rolling on")
            psi = min(psi_max, psi + dpsi)
        command(psi)
        w.step(CHECK_EVERY)
    return None


def rotate(ex: Execution, step: PlanStep) -> None:
    """Roll the object about its corners (rolling.py): the position finger follows the
    four-bar path from the grasp as it is now, the torque finger keeps contact, both pads
    high; the rolling ends when the new face lies flat on the position pad (checked by
    contact) or the path, continued by ROLL_OVERSHOOT, runs out. Once flat, the position
    finger creeps on until the face is seated (`_seated_on`)."""
    ex.to_air()
    w = ex
    ccw = _turns_ccw(step)
    pos, tq = ("right", "left") if ccw else ("left", "right")
    new_face = str(getattr(step.after.state, f"{pos}_face"))
    w.set_pads("high", "high")
    oh = w.object_in_hand()
    # the solid the twin simulates (the curved prism's rounded edges, not the planner's box)
    verts = object_shape(w.obj, w.params.size_scale).true_vertices
    theta = {s: w.finger_angle(s) for s in SIDES}
    section = cross_section(verts, oh, contact_height(verts, oh, w.hand.pad_height))
    path = roll_path(w.hand, section, theta, ccw,
                     oh.R @ w.obj.faces[new_face].normal, overshoot=ROLL_OVERSHOOT)
    if path is None:
        ex.note(f"step {step.index}: no rolling path, driving to plan angles")
        _in_hand(ex, step, 1.5)
        return
    lo, hi = ex.joint_limits(pos)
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
            if w.ticks % CHECK_EVERY == 0 and s > 0.5 and _flat_on(ex, pos, new_face, ccw):
                state["done"] = True
            else:
                state["psi"] = smooth(s) * path.psi_end
        command(state["psi"])

    w.run(duration, update)
    # the stop the position finger closes toward along the path, and how near the seating
    # may take it
    closing_up = path.theta_at(path.psi_end) >= theta[pos]

    def at_stop() -> bool:
        th = w.finger_angle(pos)
        return (hi - th if closing_up else th - lo) <= w.hand.roll_end_margin

    twisted = _seat(ex, lambda: _seated_on(ex, pos, new_face, ccw, at_stop), command,
                    state["psi"],
                    path.psi_end + ROLL_OVERSHOOT, rate * CHECK_EVERY * w.params.dt * 0.5,
                    start=oh)
    w.command_finger(pos, FingerCommand("position", w.finger_angle(pos)))
    w.run(SETTLE_S)
    if not _flat_on(ex, pos, new_face, ccw):
        th = w.finger_angle(pos)
        why = (twisted or (f"the {pos} finger stopped at its joint limit ({th:.3f} rad)"
                           if min(abs(th - lo), abs(th - hi)) < 2e-3 else "the roll ran out"))
        ex.note(f"step {step.index}: {step.primitive} ended with face "
                f"{new_face} {_to_flat_deg(ex, pos, new_face, ccw):.1f} deg short of flat on "
                f"the {pos} pad: {why}")


def move(ex: Execution, step: PlanStep) -> None:
    """Both pads low, object on the table, the arm moves the hand along n_h.

    Both fingers are position-controlled in the plan; the twin holds the left at its angle
    and runs the right as a current-limited servo so that the squeeze is the move grip."""
    ex.to_table()
    w = ex
    arm = step.arm
    if not isinstance(arm, Translate):
        raise InputError(f"step {step.index}: a move needs arm.distance (m, signed: "
                         "+ up the object along the hand normal)")
    dist = abs(arm.distance)
    sign = 1.0 if arm.distance > 0 else -1.0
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



# -- pivot ------------------------------------------------------------------------------
# Stage 1 tilts the object onto an edge by a small angle only. With the pads low in stage 2
# only ~0.1 N of pad friction acts in the pads' plane (move grip ~1 N x mu 0.05 x 2 pads), so
# the hand cannot guide the object back from a tilt: gravity lays it flat within ~0.2 s, long
# before the 3 s arc, and the pads are left r * tilt from it (~17 mm at 16 deg, 60 mm above
# the table: the pad is 30 mm tall). Measured (tools/pivot_probe.py, atlas budget 10, seed 0):
# 20 deg (the tilt before issue 9): square 1/5, curved 0/5 model-feasible pivots succeed;
# 1 deg: 5/5 and 3/5. An object tilted past its tipping angle topples: the tilt is also kept
# below it (TIP_LEVER).
PIVOT_TILT = np.radians(1.0)
PIVOT_CORRECT_S = 0.5  # s: the final slide of the low pads onto the after-state's grasp
PIVOT_TILT_MIN = np.radians(0.25)
TILT_STEP = np.radians(0.25)
# the centre of mass stays at least this far (m, horizontally) inside the edge the object
# stands on after the tilt, so that gravity tips it back toward its face
TIP_LEVER = 0.003
PRESS_STEP = 0.0005  # m: how much the arc is lowered per check while the table is lost
PRESS_MAX = 0.01


def _contact_centre(ex: Execution) -> np.ndarray | None:
    """The mean of the pads' contact points; None when neither pad touches the object (it
    is lost: the pivot ends there, and the measurement after the step reports the drop)."""
    pts = [p for side in SIDES for p, _, _ in ex.contacts(side)]
    if not pts:
        return None
    return np.mean(np.array(pts), axis=0)


def _held_tilt(ex: Execution, axis: np.ndarray) -> float:
    """How far (rad, signed about `axis`, the pivot's sense positive) the object, as sensed in
    the hand, is turned from lying flat on the face that faces the table now. The slides and
    rotation before a pivot leave it turned in the hand by a few degrees (measured on
    rectangular_prism_curved/3's final pivot under default noise: 6.6 deg), and stage 1 tilts it
    from there."""
    R = ex.object_pose().R
    normals = np.array([R @ f.normal for f in ex.obj.faces.values()])
    n = normals[int(np.argmin(normals[:, 2]))]
    down = np.array([0.0, 0.0, -1.0])
    n_p = n - (n @ axis) * axis
    d_p = down - (down @ axis) * axis
    return float(np.arctan2(axis @ np.cross(d_p, n_p), d_p @ n_p))


def _stable_tilt(ex: Execution, axis: np.ndarray, centre: np.ndarray, held: float = 0.0) -> float:
    """The largest stage-1 tilt (PIVOT_TILT down to PIVOT_TILT_MIN by TILT_STEP, from flat)
    about `axis` through `centre` after which the object, standing on its lowest edge, is
    tipped back toward its face by gravity with a lever of at least TIP_LEVER; else the most
    stable. `held`: the object's tilt from flat now (`_held_tilt`); the hand turns by the
    tilt less `held`."""
    op = ex.object_pose()
    verts = op.apply((ex.obj.vertices - ex.obj.centroid) * ex.params.size_scale)
    best, best_tq = PIVOT_TILT_MIN, np.inf
    for t in np.arange(PIVOT_TILT, PIVOT_TILT_MIN - 1e-9, -TILT_STEP):
        t = float(t)
        R = rot_about(axis, t - held)
        v = (verts - centre) @ R.T + centre
        g = R @ (op.t - centre) + centre
        edge = v[v[:, 2] < v[:, 2].min() + 1e-5].mean(axis=0)
        # gravity's torque about the edge, along `axis` per unit weight: < 0 turns it back
        tq = float(np.cross(g - edge, np.array([0.0, 0.0, -1.0])) @ axis)
        if tq <= -TIP_LEVER:
            return t
        if tq < best_tq:
            best, best_tq = t, tq
    return best


def _after_with_held_fingers(ex: Execution, step: PlanStep) -> Snapshot:
    """The pivot's after-state with the finger angles the fingers are held at now (measured):
    the pivot holds its fingers, so the hand's final orientation, and with it the axis the
    hand turns about, is the one that grasps the after-state with these angles. With the
    plan's angles (90 deg) and the fingers held at 84-86 deg (the slides before leave them
    there), the axis lay off the pads' normal and the low pads swept the object over
    (rectangular_prism_curved/3, default noise, seeds 0 and 1: it crept 5-12 deg in the arc
    in held trials and fell in two of ten; with the held angles one fell, the one that entered
    the arc at 7.5 deg; with the stage-1 tilt from flat as well none, at most 6.8 deg)."""
    held = {s: ex.finger_angle(s) for s in SIDES}
    angles = step.after.finger_angles.model_copy(update=held)
    return step.after.model_copy(update={"finger_angles": angles})


def pivot(ex: Execution, step: PlanStep) -> None:
    """Two stages (the paper's): pads high, hand and object tilt together about the contact
    normal until the object stands on an edge on the table; pads low, the hand follows an arc
    that lays the object back on the table about that edge while the hand keeps turning about
    the contact normal, so that the object ends turned relative to the pads by the planned
    angle. The hand's final orientation is the one the plan's after-state asks for, with the
    object resting where it stood; the arc turns the palm upward (fingers end pointing down).
    """
    w = ex
    ex.to_air()
    hp0 = w.hand_pose()
    # the hand's final orientation: the one that grasps the object, as it stands now, as the
    # after-state says. The plan's `distal` lies along the finger (e(theta)), not along the
    # hand's y axis: taking it for the hand's y turned the hand about an axis up to 17 deg off
    # the contact normal whenever the fingers were not at 90 deg (issue 9, tools/pivot_probe.py)
    R_final = ex.hand_pose_for(_after_with_held_fingers(ex, step)).R
    dR = R_final @ hp0.R.T
    ang = float(np.arccos(np.clip((np.trace(dR) - 1) / 2, -1, 1)))
    axis = rotation_axis(dR)
    c0 = _contact_centre(ex)
    if c0 is None:  # lost before the pivot began: a drop, not an executor error
        return
    # stage 1 tilts the object to `tilt` from lying flat, not by `tilt` from how it is held:
    # held 6.6 deg turned, it stood 7.6 deg on its rounded edge, and the low pads' drag in the
    # arc rolled it over (7.5 -> 18 -> 43 deg) until the contacts left the pads' edge
    held = _held_tilt(ex, axis)
    tilt = _stable_tilt(ex, axis, c0, held)
    # stage 1, pads high: hand + object turn by `tilt` about the contact axis, then come down
    # until the object's lowest edge meets the table
    w.set_pads("high", "high")
    ex.hold_fingers()
    t0 = w.hand_target or hp0

    def turned(angle: float, centre: np.ndarray, target: np.ndarray, base: Pose) -> Pose:
        R = rot_about(axis, angle)
        return Pose(R @ base.R, target + R @ (base.t - centre))

    ex.move_hand(turned(tilt - held, c0, c0, t0), 0.8)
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
    if c1 is None:  # lost in stage 1 (a trial's drop, measured after the step)
        return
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
    ex.note(f"pivot: arc lowered {press['dz'] * 1e3:.1f} mm to keep the table")
    # the arc's end was worked out from where the object stood before the pivot; the object
    # has since moved (it stood on an edge and was laid back). The pads, still low, slide on to
    # the grasp the after-state asks for on the object as it lies now (a sensed pose, as the
    # final orientation above): measured on the paper tasks with a pivot, 28 -> 45 of 48 runs
    # within 10 points of the prediction (square prism 1: d off by 4.9 mm before)
    ex.move_hand(ex.hand_pose_for(step.after), PIVOT_CORRECT_S)
    w.run(SETTLE_S)
    w.set_pads("high", "high")
    ex.hold_fingers()
    w.run(0.2)

