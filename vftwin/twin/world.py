"""One PyBullet world: table, object, the hand on its arm, and its low-level controls.

Every command is one a real controller could send: pad friction states, finger position targets
(with an effort limit, like a current-limited servo) or finger torques, and hand pose targets
that the arm tracks. What carries the hand (the Panda, kinematic or dynamic, or nothing) is the
world's arm driver (arms.py).

After the initial placement nothing touches the object but contact and gravity.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as pb

from vftwin.model.hand import Hand
from vftwin.model.objects import ObjectModel
from vftwin.twin import description as desc
from vftwin.twin.arms import ArmDriver, link_indices, make_arm
from vftwin.twin.grasp_frames import SIDES, Pose, matrix_from_quat, quat_from_matrix
from vftwin.twin.mechanisms import Backlash, delay_ticks, pad_spinning, residual_mu, residual_rng
from vftwin.twin.params import TwinParams
from vftwin.twin.shapes import object_shape, slabs

TABLE_HALF = (0.35, 0.35, 0.02)
TABLE_CENTRE_XY = (0.45, 0.0)
TABLE_MU = 0.8
PALM_KP = 0.3  # position gain of the palm carriage's drive (as the fingers' finger_kp)

@dataclass
class FingerCommand:
    mode: str = "position"  # position | torque
    target: float = 0.0  # rad (position)
    effort: float = desc.FINGER_EFFORT  # N m limit (position)
    torque: float = 0.0  # N m, positive closes the finger (torque)
    speed: float = 2.0  # rad/s: free closing speed (torque)


@dataclass
class World:
    client: int
    obj: ObjectModel
    hand: Hand
    params: TwinParams
    driver: ArmDriver
    object_id: int = -1
    hand_id: int = -1
    table_id: int = -1
    joint: dict[str, int] = field(default_factory=dict)
    pad: dict[str, int] = field(default_factory=dict)  # high-friction pad links
    pad_low: dict[str, int] = field(default_factory=dict)  # low-friction insert links
    fingers: dict[str, FingerCommand] = field(default_factory=dict)
    pad_state: dict[str, str] = field(default_factory=dict)
    hand_target: Pose | None = None
    time_s: float = 0.0
    ticks: int = 0
    on_tick: list[Callable[[World], None]] = field(default_factory=list)
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    _sent: dict[str, FingerCommand] = field(default_factory=dict)  # last finger commands sent
    # failure mechanisms (twin/mechanisms.py): pad switches not yet in effect (side -> state,
    # tick due), the per-switch residual's stream, each finger's gear play
    _pad_pending: dict[str, tuple[str, int]] = field(default_factory=dict)
    _residual_rng: np.random.Generator | None = None
    _backlash: dict[str, Backlash] = field(default_factory=dict)
    palm_joint: int = -1  # the actuated palm's prismatic joint (-1: a fixed palm)

    @property
    def arm(self) -> str:
        return self.driver.name

    # -- construction -------------------------------------------------------------------
    @classmethod
    def build(cls, obj: ObjectModel, hand_spec: dict[str, Any], params: TwinParams, arm: str,
              hand_pose: Pose, object_pose: Pose, gui: bool = False, visuals: bool = True
              ) -> World:
        """`visuals=False` leaves out the Panda's visual meshes (nothing renders): loading
        them was most of a trial's set-up time; the physics is the same."""
        client = pb.connect(pb.GUI if gui else pb.DIRECT)
        w = cls(client, obj, Hand.from_spec(hand_spec), params, make_arm(arm))
        w.rng = np.random.default_rng(params.seed)
        if params.pad_switch_residual > 0:
            w._residual_rng = residual_rng(params.seed)
        if params.finger_backlash > 0:
            w._backlash = {s: Backlash(params.finger_backlash) for s in SIDES}
        c = client
        pb.resetSimulation(physicsClientId=c)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=params.dt, numSolverIterations=params.solver_iterations,
            numSubSteps=0, deterministicOverlappingPairs=1, physicsClientId=c,
        )
        if params.solver_residual > 0:
            pb.setPhysicsEngineParameter(solverResidualThreshold=params.solver_residual,
                                         physicsClientId=c)
        pb.setGravity(0, 0, -9.81, physicsClientId=c)
        w._build_table()
        w._build_object(object_pose)
        w._build_hand(hand_pose, visuals or gui)
        w.hand_target = hand_pose
        return w

    def _build_table(self) -> None:
        c = self.client
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=TABLE_HALF, physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=TABLE_HALF,
                                   rgbaColor=(0.85, 0.8, 0.7, 1), physicsClientId=c)
        self.table_id = pb.createMultiBody(
            0, col, vis, basePosition=(*TABLE_CENTRE_XY, -TABLE_HALF[2]), physicsClientId=c)
        pb.changeDynamics(self.table_id, -1, lateralFriction=TABLE_MU, frictionAnchor=0,
                          physicsClientId=c)

    def _build_object(self, pose: Pose) -> None:
        c, p = self.client, self.params
        shp = object_shape(self.obj, p.size_scale)
        if shp.kind == "box":
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=shp.half_extents,
                                          physicsClientId=c)
            vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=shp.half_extents,
                                       rgbaColor=(0.2, 0.5, 0.9, 1), physicsClientId=c)
        else:
            parts = slabs(shp.vertices, p.object_slab) if p.object_slab > 0 else [shp.vertices]
            if len(parts) == 1:
                col = pb.createCollisionShape(pb.GEOM_MESH, vertices=parts[0].tolist(),
                                              physicsClientId=c)
            else:  # one convex shape per slab, each its own contact manifold
                col = _slab_shapes(c, parts)
            vis = _hull_visual(c, shp.true_vertices)
        mass = self.obj.mass * p.mass_scale
        self.object_id = pb.createMultiBody(
            mass, col, vis, basePosition=pose.t.tolist(),
            baseOrientation=quat_from_matrix(pose.R),
            baseInertialFramePosition=(0, 0, 0),
            baseInertialFrameOrientation=shp.inertia_orientation, physicsClientId=c,
        )
        # Bullet reports a base's pose in its inertial frame: keep the object frame in it
        self._inertial_R = matrix_from_quat(shp.inertia_orientation)
        diag = [x * p.mass_scale for x in shp.inertia_diagonal]
        pb.changeDynamics(
            self.object_id, -1, localInertiaDiagonal=diag,
            lateralFriction=p.object_mu, spinningFriction=0.0, rollingFriction=0.0,
            linearDamping=0.0, angularDamping=0.0, frictionAnchor=0, physicsClientId=c,
        )

    def _build_hand(self, pose: Pose, visuals: bool = True) -> None:
        self.driver.build(self, pose, visuals)
        names = link_indices(self.client, self.hand_id)
        self.joint = {"left": names[desc.LEFT_JOINT], "right": names[desc.RIGHT_JOINT]}
        self.pad = {"left": names["link:" + desc.LEFT_PAD],
                    "right": names["link:" + desc.RIGHT_PAD]}
        self.pad_low = {"left": names["link:" + desc.LEFT_PAD + desc.LOW_SUFFIX],
                        "right": names["link:" + desc.RIGHT_PAD + desc.LOW_SUFFIX]}
        drive = self.hand.palm_actuation
        if drive is not None:  # the palm's carriage, at the file's width, held by its drive
            self.palm_joint = names[desc.PALM_JOINT]
            pb.resetJointState(self.hand_id, self.palm_joint, self.hand.palm_width,
                               physicsClientId=self.client)
            self.command_palm(self.hand.palm_width)
        self._set_up_pads()

    def _set_up_pads(self) -> None:
        c, p = self.client, self.params
        kwargs = {}
        if p.pad_stiffness > 0:
            # rubber pads: compliant contact lets a pad a few degrees off parallel still
            # bear on the whole face instead of one edge
            k = p.pad_stiffness
            m = self.obj.mass * p.mass_scale
            kwargs = {"contactStiffness": k, "contactDamping": 2.0 * np.sqrt(k * m)}
        for side in SIDES:
            pb.setJointMotorControl2(self.hand_id, self.joint[side], pb.VELOCITY_CONTROL,
                                     force=0, physicsClientId=c)
            if p.pad_model == "friction":
                # one surface: its coefficient is changed at run time (set_pads), never
                # anchored, so a persistent contact point cannot keep the old coefficient
                surfaces = ((self.pad[side], p.pad_mu_high, 0),)
                for body, link in ((self.object_id, -1), (self.table_id, -1)):
                    pb.setCollisionFilterPair(self.hand_id, body, self.pad_low[side], link, 0,
                                              physicsClientId=c)
            else:
                # two surfaces per pad, each with its friction for good: high (anchored,
                # TWIN.md) and the low insert
                surfaces = ((self.pad[side], p.pad_mu_high, int(p.friction_anchor)),
                            (self.pad_low[side], p.pad_mu_low, 0))
                # the insert never meets the table (one surface there is enough)
                pb.setCollisionFilterPair(self.hand_id, self.table_id, self.pad_low[side], -1,
                                          0, physicsClientId=c)
            for link, mu, anchor in surfaces:
                spin = pad_spinning(p.pad_spin_friction, p.pad_spin_lever, mu)
                pb.changeDynamics(self.hand_id, link, lateralFriction=mu, frictionAnchor=anchor,
                                  spinningFriction=spin, rollingFriction=0.0,
                                  physicsClientId=c, **kwargs)
            self.fingers[side] = FingerCommand("position", self.finger_angle(side))
        self.set_pads("high", "high")

    def contact_link(self, side: str) -> int:
        """The pad link the object touches on `side` now (the insert while a dual-surface pad
        is low)."""
        if self.params.pad_model == "dual-surface" and self.pad_state.get(side) == "low":
            return self.pad_low[side]
        return self.pad[side]

    # -- state --------------------------------------------------------------------------
    def finger_angle(self, side: str) -> float:
        """The angle the finger's servo reports (with gear play: its motor's, not the link's)."""
        link = self.link_angle(side)
        return self._backlash[side].reading(link) if self._backlash else link

    def link_angle(self, side: str) -> float:
        """The finger link's true joint angle (rad)."""
        st = pb.getJointState(self.hand_id, self.joint[side], physicsClientId=self.client)
        return float(st[0])

    def set_finger_angle(self, side: str, theta: float) -> None:
        """Initial placement of a finger (before any contact), not used during execution."""
        pb.resetJointState(self.hand_id, self.joint[side], theta, physicsClientId=self.client)
        if self._backlash:
            self._backlash[side].reset(theta)

    def hand_pose(self) -> Pose:
        return self.driver.hand_pose(self)

    def object_pose(self) -> Pose:
        pos, q = pb.getBasePositionAndOrientation(self.object_id, physicsClientId=self.client)
        return Pose(matrix_from_quat(q) @ self._inertial_R.T, np.array(pos))

    def object_in_hand(self) -> Pose:
        return self.hand_pose().inverse() * self.object_pose()

    def contacts(self, side: str) -> list[tuple[np.ndarray, np.ndarray, float]]:
        """(point on object, normal from object to pad, normal force) in world coordinates."""
        pts = pb.getContactPoints(self.object_id, self.hand_id, -1, self.contact_link(side),
                                  physicsClientId=self.client)
        return [(np.array(p[5]), -np.array(p[7]), float(p[9])) for p in pts]

    def table_contacts(self) -> list[Any]:
        return pb.getContactPoints(self.object_id, self.table_id, physicsClientId=self.client)

    # -- commands -----------------------------------------------------------------------
    def set_pads(self, left: str, right: str) -> None:
        """Switch each pad's friction; takes effect on the next step.

        `dual-surface`: the object meets the high pad or the low insert (the same box), never
        both, with fresh contact points. `friction`: the pad's own lateralFriction changes
        (changeDynamics), and its contact points with the object are renewed (_renew) so
        that none keeps the coefficient it was made with."""
        delay = delay_ticks(self.params.pad_switch_delay, self.params.dt)
        for side, state in (("left", left), ("right", right)):
            if delay and side in self.pad_state:  # pad_switch_delay: in effect later
                pending = self._pad_pending.get(side)
                if state == self.pad_state[side]:
                    self._pad_pending.pop(side, None)  # back to what it is: nothing to do
                elif pending is None or pending[0] != state:
                    self._pad_pending[side] = (state, self.ticks + delay)
                continue
            self._engage_pad(side, state)

    def pad_command(self, side: str) -> str:
        """The friction state last commanded on `side` (pad_state is the one in effect)."""
        pending = self._pad_pending.get(side)
        return pending[0] if pending else self.pad_state[side]

    def _engage_pad(self, side: str, state: str) -> None:
        if self.pad_state.get(side) != state:
            if self.params.pad_model == "friction":
                self._set_pad_friction(side, state)
            else:
                self._set_pad_surface(side, state)
        rgba = (0.8, 0.2, 0.2, 1) if state == "high" else (0.55, 0.85, 1.0, 1)
        pb.changeVisualShape(self.hand_id, self.pad[side], rgbaColor=rgba,
                             physicsClientId=self.client)
        self.pad_state[side] = state

    def _apply_pending_pads(self) -> None:
        for side, (state, due) in list(self._pad_pending.items()):
            if self.ticks >= due:
                del self._pad_pending[side]
                self._engage_pad(side, state)

    def _low_mu(self) -> float:
        """The low coefficient this switch engages (pad_switch_residual: partly high)."""
        p = self.params
        if self._residual_rng is None:
            return p.pad_mu_low
        return residual_mu(p.pad_mu_low, p.pad_mu_high, p.pad_switch_residual,
                           self._residual_rng)

    def _set_pad_surface(self, side: str, state: str) -> None:
        c, high = self.client, state == "high"
        if not high and self._residual_rng is not None:
            p, mu = self.params, self._low_mu()
            pb.changeDynamics(self.hand_id, self.pad_low[side], lateralFriction=mu,
                              spinningFriction=pad_spinning(p.pad_spin_friction,
                                                            p.pad_spin_lever, mu),
                              physicsClientId=c)
        pb.setCollisionFilterPair(self.object_id, self.hand_id, -1, self.pad[side],
                                  int(high), physicsClientId=c)
        pb.setCollisionFilterPair(self.object_id, self.hand_id, -1, self.pad_low[side],
                                  int(not high), physicsClientId=c)

    def _set_pad_friction(self, side: str, state: str) -> None:
        p = self.params
        mu = p.pad_mu_high if state == "high" else self._low_mu()
        spin = pad_spinning(p.pad_spin_friction, p.pad_spin_lever, mu)
        pb.changeDynamics(self.hand_id, self.pad[side], lateralFriction=mu, frictionAnchor=0,
                          spinningFriction=spin, physicsClientId=self.client)
        if p.pad_renew:
            self._renew(side)

    def _renew(self, side: str) -> None:
        """Drop the pad's cached contact points with the object before the next step (the
        collision pair switched off and on again), so Bullet makes them afresh."""
        c = self.client
        pb.setCollisionFilterPair(self.object_id, self.hand_id, -1, self.pad[side], 0,
                                  physicsClientId=c)
        pb.setCollisionFilterPair(self.object_id, self.hand_id, -1, self.pad[side], 1,
                                  physicsClientId=c)

    def command_finger(self, side: str, cmd: FingerCommand) -> None:
        self.fingers[side] = cmd

    # -- the actuated palm (a hand file's palm_actuation; vftwin/twin/description.py) -----
    def palm_width(self) -> float:
        """The palm width (m) the carriage's joint is at now (the file's width if fixed)."""
        if self.palm_joint < 0:
            return self.hand.palm_width
        st = pb.getJointState(self.hand_id, self.palm_joint, physicsClientId=self.client)
        return float(st[0])

    def command_palm(self, width: float) -> None:
        """Drive the palm toward `width` (m), clamped to the file's range, in position control
        at the file's speed and force limits; takes effect from the next step."""
        drive = self.hand.palm_actuation
        if drive is None:
            raise ValueError(f"hand {self.hand.name!r} has no actuated palm (palm_actuation)")
        target = min(max(width, drive.lo), drive.hi)
        pb.setJointMotorControl2(self.hand_id, self.palm_joint, pb.POSITION_CONTROL,
                                 targetPosition=target, force=drive.force,
                                 positionGain=PALM_KP, velocityGain=1.0,
                                 maxVelocity=drive.speed, physicsClientId=self.client)

    def sync_palm(self) -> None:
        """Make `hand` (what the twin's geometry reads: joint origins, measurements) the
        hand at the palm width the joint is at now."""
        if self.palm_joint >= 0:
            self.hand = self.hand.with_palm(round(self.palm_width(), 6))

    def _apply_fingers(self) -> None:
        c = self.client
        for side in SIDES:
            cmd, j = self.fingers[side], self.joint[side]
            if self._sent.get(side) == cmd:  # Bullet keeps a motor's settings: send changes only
                continue
            self._sent[side] = cmd
            gear = self._backlash.get(side)
            if cmd.mode == "torque":
                # a torque-limited velocity servo: closes at cmd.speed when free, and
                # pushes (or yields) with exactly cmd.torque once it meets the object
                sign = -1.0 if side == "left" else 1.0  # closing: left turns cw, right ccw
                if gear is not None:
                    gear.torque(sign if cmd.torque >= 0 else -sign)
                pb.setJointMotorControl2(self.hand_id, j, pb.VELOCITY_CONTROL,
                                         targetVelocity=sign * cmd.speed,
                                         force=cmd.torque, physicsClientId=c)
            else:
                target = (cmd.target if gear is None
                          else gear.position(cmd.target, self.link_angle(side)))
                pb.setJointMotorControl2(
                    self.hand_id, j, pb.POSITION_CONTROL, targetPosition=target,
                    force=cmd.effort, positionGain=self.params.finger_kp, velocityGain=1.0,
                    maxVelocity=desc.FINGER_VELOCITY, physicsClientId=c,
                )

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            if self._pad_pending:
                self._apply_pending_pads()
            self._apply_fingers()
            if self.hand_target is not None:
                self.driver.apply(self, self.hand_target)
            pb.stepSimulation(physicsClientId=self.client)
            self.driver.after_step(self)
            self.ticks += 1
            self.time_s = self.ticks * self.params.dt
            for cb in self.on_tick:
                cb(self)

    def run(self, duration: float, update: Callable[[float], None] | None = None) -> None:
        """Step for `duration` s; `update(s)` (s in [0, 1]) sets the commands before each tick."""
        n = max(1, int(round(duration / self.params.dt)))
        for i in range(n):
            if update is not None:
                update((i + 1) / n)
            self.step()

    def arm_report(self) -> dict[str, Any] | None:
        """The arm's worst shortfall from the hand targets (None if the arm measures none)."""
        return self.driver.report()

    def close(self) -> None:
        self.driver.close()
        if pb.isConnected(self.client):
            pb.disconnect(self.client)


def _slab_shapes(client: int, parts: list[np.ndarray]) -> int:
    """One compound collision shape of convex slabs. PyBullet takes a compound's meshes only
    from files, and reads them here: they live in a temporary folder for the call (a noisy
    trial's scaled object would leave a new set behind every time)."""
    with tempfile.TemporaryDirectory(prefix="vftwin-slabs-") as tmp:
        files = []
        for i, v in enumerate(parts):
            f = Path(tmp) / f"slab{i}.obj"
            f.write_text(desc.obj_text(v))
            files.append(str(f))
        return pb.createCollisionShapeArray(shapeTypes=[pb.GEOM_MESH] * len(files),
                                            fileNames=files, physicsClientId=client)


def _hull_visual(client: int, verts: np.ndarray) -> int:
    import trimesh

    hull = trimesh.convex.convex_hull(verts)
    return pb.createVisualShape(
        pb.GEOM_MESH, vertices=hull.vertices.tolist(), indices=hull.faces.flatten().tolist(),
        rgbaColor=(0.2, 0.5, 0.9, 1), physicsClientId=client,
    )
