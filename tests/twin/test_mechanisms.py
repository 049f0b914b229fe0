"""The robot's failure mechanisms (twin/mechanisms.py) change the twin's physics, measurably,
and leave it unchanged at 0 (their defaults).

* pad_switch_delay: the pad's lateralFriction in PyBullet (getDynamicsInfo) stays at its old
  value for the delay after the command, then takes the new one.
* pad_switch_residual: a pad switched to low has a coefficient between low and
  low + residual x (high - low), drawn per switch.
* finger_backlash: the finger link stops up to half the play short of where its servo says
  it is (the play operator), and a move that reverses takes up the play first.
* grip_droop: the torque finger's grip falls as exp(-droop t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as pb
import pytest

from tests.twin.handplans import make_plan
from vftwin.schemas.noise_parameters import NOISE_PARAMETERS
from vftwin.twin.mechanisms import Backlash, grip_scale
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
            check_plan(make_plan("square_prism", "1", ["slide_right_down"])), arm="floating",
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
