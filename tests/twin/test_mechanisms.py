"""The robot's failure mechanisms (twin/mechanisms.py) change the twin's physics, measurably,
and leave it unchanged at 0 (their defaults).

* pad_switch_delay: the pad's lateralFriction in PyBullet (getDynamicsInfo) stays at its old
  value for the delay after the command, then takes the new one.
* pad_switch_residual: a pad switched to low has a coefficient between low and
  low + residual x (high - low), drawn per switch.
* finger_backlash: the finger link stops up to half the play short of where its servo says
  it is (the play operator), and a move that reverses takes up the play first.
* grip_droop: the torque finger's grip falls as exp(-droop t).
* grip_nominal: the move grip is set from the files' friction and mass, not the draws.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as pb
import pytest

from tests.twin.handplans import make_plan
from vftwin.schemas.noise_parameters import NOISE_PARAMETERS
from vftwin.twin.mechanisms import Backlash, grip_estimate, grip_scale
from vftwin.twin.params import TwinParams
from vftwin.twin.plan_check import check_plan
from vftwin.twin.trial import run_trial

MECHANISMS = [p.name for p in NOISE_PARAMETERS if p.fit == "value"]


@dataclass
class PadLog:
    """Per tick: each pad's commanded state, its state in effect and its lateralFriction as
    PyBullet holds it (getDynamicsInfo), and each finger's servo reading and link angle."""

    rows: list[dict[str, Any]] = field(default_factory=list)

    def attach(self, world: Any) -> None:
        world.on_tick.append(self.tick)

    def finish(self, world: Any, plan: Any, last: Any) -> None:
        return None

    def tick(self, w: Any) -> None:
        row: dict[str, Any] = {"tick": w.ticks}
        for side in ("left", "right"):
            info = pb.getDynamicsInfo(w.hand_id, w.pad[side], physicsClientId=w.client)
            row[side] = (
                w.pad_command(side),
                w.pad_state[side],
                float(info[1]),
                w.finger_angle(side),
                w.link_angle(side),
            )
        self.rows.append(row)


def _slide(params: dict[str, Any]) -> tuple[dict[str, Any], PadLog]:
    log = PadLog()
    res = run_trial(
        check_plan(make_plan("square_prism", "1", ["slide_right_down"])),
        arm="floating",
        params=params,
        recorder=log,
    )
    return res, log


def _switches(log: PadLog, side: str) -> list[tuple[int, int]]:
    """(tick commanded, tick in effect) of each change of `side`'s pad to low."""
    out, asked = [], None
    prev_cmd, prev_eff = "high", "high"
    for r in log.rows:
        cmd, eff = r[side][0], r[side][1]
        if cmd == "low" and prev_cmd != "low":
            asked = r["tick"]
        if eff == "low" and prev_eff != "low" and asked is not None:
            out.append((asked, r["tick"]))
        prev_cmd, prev_eff = cmd, eff
    return out


def test_without_mechanisms_the_switch_is_at_once() -> None:
    res, log = _slide({})
    assert all(res["params"][k] == 0.0 for k in MECHANISMS)
    sw = _switches(log, "right")
    assert sw and all(b - a <= 1 for a, b in sw)
    low = [r["right"][2] for r in log.rows if r["right"][1] == "low"]
    assert low and max(low) == pytest.approx(res["params"]["pad_mu_low"])


def test_a_switch_delay_keeps_the_old_friction_in_pybullet_for_the_delay() -> None:
    delay = 0.1
    res, log = _slide({"pad_switch_delay": delay})
    p = res["params"]
    sw = _switches(log, "right")
    assert sw
    n = round(delay / p["dt"])
    by_tick = {r["tick"]: r for r in log.rows}
    for asked, done in sw:
        assert done - asked == pytest.approx(n, abs=1)
        # commanded low, still high in PyBullet until the delay is over
        mus = [by_tick[t]["right"][2] for t in range(asked, done) if t in by_tick]
        assert mus and all(m == pytest.approx(p["pad_mu_high"]) for m in mus)
        assert by_tick[done]["right"][2] == pytest.approx(p["pad_mu_low"])


def test_a_residual_leaves_a_low_pad_partly_high() -> None:
    res, log = _slide({"pad_switch_residual": 0.5, "seed": 3})
    p = res["params"]
    low = {r["right"][2] for r in log.rows if r["right"][1] == "low"}
    assert low
    for mu in low:
        assert (
            p["pad_mu_low"]
            < mu
            <= p["pad_mu_low"] + 0.5 * (p["pad_mu_high"] - p["pad_mu_low"]) + 1e-12
        )


def test_backlash_leaves_the_link_short_of_the_servo_reading() -> None:
    play = 0.04
    _, log0 = _slide({})
    _, log = _slide({"finger_backlash": play})
    err0 = max(abs(r[s][3] - r[s][4]) for r in log0.rows for s in ("left", "right"))
    err = [abs(r[s][3] - r[s][4]) for r in log.rows for s in ("left", "right")]
    assert err0 == 0.0
    assert max(err) == pytest.approx(play / 2, rel=1e-6)  # the play taken up: half of it
    assert all(e <= play / 2 + 1e-12 for e in err)


def test_the_play_operator() -> None:
    g = Backlash(0.02)
    assert g.position(0.5, 0.5) == 0.5  # first command: no offset
    assert g.position(0.6, 0.5) == pytest.approx(0.59)  # moving up: the link lags 0.01
    assert g.reading(0.59) == pytest.approx(0.6)
    assert g.position(0.595, 0.59) == pytest.approx(0.59)  # reversing inside the play: stays
    assert g.position(0.5, 0.59) == pytest.approx(0.51)  # reversed past it: lags the other way
    g.torque(-1.0)
    assert g.reading(0.4) == pytest.approx(0.39)
    assert g.position(0.39, 0.4) == pytest.approx(0.4)  # holding what the servo reads


def test_grip_droop_lowers_the_torque_fingers_grip() -> None:
    assert grip_scale(0.0, 100.0) == 1.0
    assert grip_scale(0.02, 10.0) == pytest.approx(math.exp(-0.2))
    base, droop = _torques({}), _torques({"grip_droop": 0.05})
    assert base and droop
    t_b, f_b = base[-1]
    t_d, f_d = droop[-1]
    assert f_d == pytest.approx(f_b * math.exp(-0.05 * t_d), rel=0.05)


def _torques(params: dict[str, Any]) -> list[tuple[float, float]]:
    """(time, torque) of each torque command the right finger gets in one slide."""
    from vftwin.twin import world as world_mod

    seen: list[tuple[float, float]] = []
    orig = world_mod.World.command_finger

    def spy(self: Any, side: str, cmd: Any) -> None:
        if side == "left" and cmd.mode == "torque":
            seen.append((self.time_s, cmd.torque))
        orig(self, side, cmd)

    world_mod.World.command_finger = spy  # type: ignore[method-assign]
    try:
        run_trial(
            check_plan(make_plan("square_prism", "1", ["slide_right_down"])),
            arm="floating",
            params=params,
        )
    finally:
        world_mod.World.command_finger = orig  # type: ignore[method-assign]
    return seen


def test_mechanisms_are_checked() -> None:
    from vftwin.errors import InputError

    with pytest.raises(InputError, match="pad_switch_delay must be >= 0"):
        TwinParams.from_dict(0, {}, {"pad_switch_delay": -0.1})
    with pytest.raises(InputError, match="pad_switch_residual must be at most 1"):
        TwinParams.from_dict(0, {}, {"pad_switch_residual": 1.5})
    assert np.isclose(TwinParams.from_dict(0, {}, {"finger_backlash": 0.01}).finger_backlash, 0.01)


def _spinning(w: Any, side: str) -> float:
    info = pb.getDynamicsInfo(w.hand_id, w.contact_link(side), physicsClientId=w.client)
    return float(info[7])  # spinning friction


@dataclass
class SpinLog:
    """Per tick: each pad's state in effect and the spinning friction of the link the object
    touches (getDynamicsInfo)."""

    rows: list[tuple[str, float]] = field(default_factory=list)

    def attach(self, world: Any) -> None:
        world.on_tick.append(self.tick)

    def finish(self, world: Any, plan: Any, last: Any) -> None:
        return None

    def tick(self, w: Any) -> None:
        self.rows.extend((w.pad_state[s], _spinning(w, s)) for s in ("left", "right"))


@pytest.mark.parametrize("pad_model", ["friction", "dual-surface"])
def test_pad_torsion_is_the_pads_spinning_friction_in_either_state(pad_model: str) -> None:
    for spin in (0.0, 0.004):
        log = SpinLog()
        run_trial(
            check_plan(make_plan("square_prism", "1", ["slide_right_down"])),
            arm="floating",
            params={"pad_spin_friction": spin, "pad_model": pad_model},
            recorder=log,
        )
        assert {st for st, _ in log.rows} == {"high", "low"}
        assert all(mu == pytest.approx(spin) for _, mu in log.rows)


@pytest.fixture(scope="module")
def square_pivot(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """The square prism's pivot (the last step of the authors' plan 1) alone, from the plan's
    state before it."""
    from tools.mechanism_probe import pivot_alone, pivot_index
    from tools.paper_plans import main as paper_plans

    out = tmp_path_factory.mktemp("plans")
    assert paper_plans([str(out), "--tasks", "square_prism/1"]) == 0
    plan = check_plan(json.loads((out / "square_prism__1.json").read_text()))
    k = pivot_index(plan)
    assert k == len(plan.steps) - 1
    return pivot_alone(plan, k)


@dataclass
class ObjectTurn:
    """The object's turn in the world (deg) since the pivot's arc began (the pads low)."""

    start: np.ndarray | None = None
    turn: list[float] = field(default_factory=list)

    def attach(self, world: Any) -> None:
        world.on_tick.append(self.tick)

    def finish(self, world: Any, plan: Any, last: Any) -> None:
        return None

    def tick(self, w: Any) -> None:
        if w.pad_state["left"] != "low":
            return
        R = w.object_pose().R
        if self.start is None:
            self.start = R
        c = (np.trace(R @ self.start.T) - 1.0) / 2.0
        self.turn.append(math.degrees(math.acos(float(np.clip(c, -1.0, 1.0)))))


def test_pad_torsion_drags_the_object_round_in_a_pivot(square_pivot: Any) -> None:
    """At 0 the hand turns about the object, which stays on the table (a few degrees of
    rocking); with torsional friction the pads drag it round with the hand and lose it."""
    free, held = ObjectTurn(), ObjectTurn()
    res0 = run_trial(square_pivot, seed=0, recorder=free)
    res1 = run_trial(square_pivot, seed=0, params={"pad_spin_friction": 0.006}, recorder=held)
    assert not res0["dropped"] and max(free.turn) < 5.0
    assert res1["dropped"] and max(held.turn) > 45.0


def test_no_shipped_profile_draws_a_mechanism() -> None:
    """The shipped profiles' trials stay as they were: every mechanism is off (0) in them, but
    in `robot`, the calibrations' base, which is `default` with a robot's controller."""
    from vftwin.campaign.noise import load_profile, profile_names

    names = profile_names()
    assert {"nominal", "default", "friction", "stress", "robot"} <= set(names)
    for name in names:
        drawn = set(load_profile(name).params) & set(MECHANISMS)
        assert drawn == ({"grip_nominal"} if name == "robot" else set()), name
    robot, default = load_profile("robot").params, load_profile("default").params
    assert robot.pop("grip_nominal") == {"dist": "const", "value": 1.0}
    assert robot == default


def _move_grip(grip_nominal: float, pad_mu_low: float, mass_scale: float) -> float:
    """Executor.move_grip_force for a 50 g object of friction 1 on a hand whose file says
    mu_low 0.05, the trial's draws as given."""
    from types import SimpleNamespace

    from vftwin.twin.executor import Execution

    params = TwinParams.from_dict(
        0, {}, {"grip_nominal": grip_nominal, "pad_mu_low": pad_mu_low, "mass_scale": mass_scale}
    )
    world = SimpleNamespace(params=params, obj=SimpleNamespace(mass=0.05, friction=1.0))
    ex = SimpleNamespace(world=world, hand=SimpleNamespace(mu_low=0.05))
    return float(Execution.move_grip_force(ex))  # type: ignore[arg-type]


def test_the_move_grip_from_the_files_ignores_the_draws() -> None:
    nominal = 0.2 * 0.05 * 9.81 / (2 * 0.05)
    # the twin as before: the controller knows the drawn friction and mass
    assert _move_grip(0.0, 0.05, 1.0) == pytest.approx(nominal)
    assert _move_grip(0.0, 0.15, 1.2) == pytest.approx(nominal * 1.2 / 3)
    # a robot's controller: the files' values, whatever was drawn
    for mu, m in ((0.05, 1.0), (0.15, 1.2), (0.02, 0.8)):
        assert _move_grip(1.0, mu, m) == pytest.approx(nominal)
    assert _move_grip(0.5, 0.2, 1.0) == pytest.approx(nominal / 2)  # sqrt(4): halfway in logs
    assert grip_estimate(0.25, 1.0, 0.05, 0.05) == pytest.approx((1.0, 0.05))
    from vftwin.errors import InputError

    with pytest.raises(InputError, match="grip_nominal must be at most 1"):
        TwinParams.from_dict(0, {}, {"grip_nominal": 1.5})


def test_a_robots_move_grip_is_the_same_for_any_low_friction_draw() -> None:
    """In the twin: a move's squeeze (the right finger's torque) follows the drawn low
    friction at grip_nominal 0 and stays where the files put it at 1."""
    seen = {
        (g, mu): _move_torques({"grip_nominal": g, "pad_mu_low": mu})
        for g in (0.0, 1.0)
        for mu in (0.05, 0.1)
    }
    assert all(seen.values())
    grip = {k: min(v) for k, v in seen.items()}  # the move's squeeze, below the hold's grip
    lo, hi = grip[(0.0, 0.05)], grip[(0.0, 0.1)]
    assert hi == pytest.approx(lo / 2, rel=0.1)  # twice the friction: half the grip
    assert grip[(1.0, 0.1)] == pytest.approx(grip[(1.0, 0.05)], rel=0.1)
    assert grip[(1.0, 0.1)] == pytest.approx(lo, rel=0.1)


def _move_torques(params: dict[str, Any]) -> list[float]:
    """The torque commands the right finger gets in one move (both pads low)."""
    from vftwin.twin import world as world_mod

    seen: list[float] = []
    orig = world_mod.World.command_finger

    def spy(self: Any, side: str, cmd: Any) -> None:
        if side == "right" and cmd.mode == "torque":
            seen.append(cmd.torque)
        orig(self, side, cmd)

    world_mod.World.command_finger = spy  # type: ignore[method-assign]
    try:
        run_trial(
            check_plan(make_plan("square_prism", "1", ["move_up"])), arm="floating", params=params
        )
    finally:
        world_mod.World.command_finger = orig  # type: ignore[method-assign]
    return seen
