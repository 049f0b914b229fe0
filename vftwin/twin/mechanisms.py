"""The real hand's failure mechanisms as twin physics (issue 31; TwinParams' MECHANISMS).

Each one changes what the hand physically does, never the outcome directly: no mechanism
drops the object, and none knows the object or the task.

* `pad_switch_delay` (s): a commanded pad friction change takes effect this long later; until
  then the pad keeps its old coefficient (World.set_pads schedules it, World.step applies it).
* `pad_switch_residual` (fraction): a pad switched to low still grips u x residual of the way
  from its low to its high coefficient, u uniform in [0, 1] drawn per switch (the high
  surface partly engaged). Its own random stream, so the other draws are unchanged.
* `finger_backlash` (rad): lost motion in a finger's gear train, the classic play operator
  (`Backlash`): the link follows the motor only once the motor has taken up the play, and the
  servo reads the motor, so the finger angle it reports is off by up to half the play.
* `grip_droop` (1/s): the grip force falls as exp(-grip_droop t) over the trial (`grip_scale`).
* `pad_spin_friction` (m): the pads' torsional friction. A compliant pad bears on a face over a
  patch, not at points, and the patch twists with the object before it slips, whichever
  surface is engaged: Bullet's spinningFriction on the pad links (World._set_up_pads and every
  switch), a torque of up to this x the object's friction coefficient x the normal force at
  each contact point (Bullet combines the pad's spinning with the object's lateral friction).
  Only a turn about the contact normal meets it: the PIVOT's arc, where the hand turns about
  the object held by low pads, and a pad that twists the object drags it round with the hand.
* `grip_nominal` (share): what the controller knows when it sets the move grip (both pads low,
  0.2 x the weight / (2 mu_low mu_object): light enough that moving up does not lift the
  object). At 0 the twin's controller knows the trial's drawn friction and mass, which no
  robot does; at 1 it knows only the hand's and the object's files (`grip_estimate`). A low
  pad that grips more than its file says then presses as hard as the file asks, so the
  pivot's torsion and the moves' drag grow with the real friction instead of cancelling.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np


def residual_rng(seed: int) -> np.random.Generator:
    """The stream of the per-switch residual engagement (independent of the world's rng)."""
    return np.random.default_rng([seed, zlib.crc32(b"pad_switch_residual")])


def residual_mu(low: float, high: float, residual: float, rng: np.random.Generator) -> float:
    """A low pad's coefficient with the high surface engaged u x residual (u ~ U(0, 1))."""
    if residual <= 0:
        return low
    return low + float(rng.uniform(0.0, 1.0)) * residual * (high - low)


def grip_scale(droop: float, t: float) -> float:
    """The grip force's share left after t seconds of a trial."""
    return math.exp(-droop * t) if droop > 0 else 1.0


def grip_estimate(w: float, mass_scale: float, mu: float, mu_nominal: float) -> tuple[float, float]:
    """The controller's estimate of the object's mass factor and the low pads' contact
    friction (pad x object) when it knows the files' values with weight w and the trial's
    draws with 1 - w (geometric): w 1 is a robot's controller, which knows its files only."""
    return mass_scale ** (1.0 - w), mu_nominal**w * max(mu, 1e-12) ** (1.0 - w)


def delay_ticks(delay: float, dt: float) -> int:
    """Whole simulation ticks of a pad switch delay (at least 1 for any delay > 0)."""
    return max(1, int(round(delay / dt))) if delay > 0 else 0


@dataclass
class Backlash:
    """A finger's gear play: the motor angle the servo commands and reads, the link angle the
    pad sits at. `play` rad of dead band: the link target moves only when the motor is more
    than play / 2 from it. In torque mode the gears are engaged in the pushing direction."""

    play: float
    motor: float | None = None
    output: float | None = None
    pushing: float = 0.0  # torque mode: the sign of the motor's push on the link (0: position)

    def reset(self, theta: float) -> None:
        self.motor, self.output, self.pushing = theta, theta, 0.0

    def position(self, target: float, link: float) -> float:
        """The link target for a motor target (rad)."""
        if self.pushing:  # from torque mode: engaged on the pushing side
            self.motor, self.output = link + self.pushing * self.play / 2, link
            self.pushing = 0.0
        if self.motor is None or self.output is None:
            self.reset(target)
            return target
        half = self.play / 2
        o = self.output
        if target - o > half:
            o = target - half
        elif target - o < -half:
            o = target + half
        self.motor, self.output = target, o
        return o

    def torque(self, direction: float) -> None:
        self.pushing = 1.0 if direction >= 0 else -1.0

    def reading(self, link: float) -> float:
        """The angle the servo reports (its motor's) when the link is at `link`."""
        if self.pushing:
            return link + self.pushing * self.play / 2
        if self.motor is None or self.output is None:
            return link
        return link + (self.motor - self.output)
