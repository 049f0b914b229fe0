"""Where the task is set up for the Panda: the hand heading whose hand path the arm can follow.

The twin sets a task up with the hand's distal direction along `TwinParams.hand_heading`
(default -90 deg: from the side), the object in front of the fingertips. Turning the heading
turns the whole grasp about the table centre (vftwin/twin/trial.py `grasp_poses`), so in the
hand's frame the physics is the same and only the arm's reach changes. A plan whose hand path
leaves the Panda's reach at the default heading (`rectangular_prism_curved/3`'s pivot, 120 mm
out with joint 2 at its limit) is set up at the first candidate heading whose path it can
follow.

The path is measured, not guessed: one dry run of the trial (its own parameters) on the
floating hand (no arm, the same commands and contacts) records the hand target every IK tick;
that path, turned about the table centre for each candidate heading, is replayed through the
Panda's kinematic arm as a trial drives it (`KinematicArm.reach`, warm-started, joint limits
kept). Nothing here looks at whether the plan then passes: the choice is the arm's reach
alone.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from vftwin.twin.arm import REACH_TOL_M, REACH_TOL_RAD, KinematicArm
from vftwin.twin.arms import IK_EVERY
from vftwin.twin.grasp_frames import Pose, rot_about
from vftwin.twin.params import TwinParams
from vftwin.twin.world import TABLE_CENTRE_XY

if TYPE_CHECKING:
    from vftwin.schemas.plan import PlanFile
    from vftwin.schemas.trial import TrialResult

DEFAULT_HEADING = TwinParams.hand_heading  # -90 deg: from the side
# tried in this order after the default: from the other side, then away from the robot
CANDIDATES = (DEFAULT_HEADING, math.pi / 2, 0.0)
SET_UP_ARMS = ("panda",)  # the arms whose reach a trial reports (the kinematic Panda)
SETUP_EVENT = "set up at hand heading"  # how a trial's events say it was set up elsewhere


@dataclass
class PathRecorder:
    """A trial recorder (`run_trial(recorder=...)`) that keeps the hand target at every IK
    tick, as (target, ticks held) with repeats merged."""

    path: list[list[Any]] = field(default_factory=list)

    def attach(self, world: Any) -> None:
        self.path.append([world.hand_pose(), 1])
        world.on_tick.append(self._tick)

    def _tick(self, world: Any) -> None:
        if (world.ticks - 1) % IK_EVERY or world.hand_target is None:
            return
        last = self.path[-1]
        if last[0] is world.hand_target:
            last[1] += 1
        else:
            self.path.append([world.hand_target, 1])

    def finish(self, world: Any, plan: Any, measured: Any) -> None:
        return None


@dataclass(frozen=True)
class Reach:
    heading: float  # rad
    max_error_m: float
    max_error_rad: float

    @property
    def in_reach(self) -> bool:
        return bool(self.max_error_m <= REACH_TOL_M and self.max_error_rad <= REACH_TOL_RAD)


def turned(pose: Pose, angle: float) -> Pose:
    """`pose` turned by `angle` about the vertical through the table centre."""
    R = rot_about(np.array([0.0, 0.0, 1.0]), angle)
    c = np.array([*TABLE_CENTRE_XY, 0.0])
    return Pose(R @ pose.R, c + R @ (pose.t - c))


# runs one trial as `vftwin.twin.trial.trial_record` does (plan, arm=, seed=, params=,
# recorder=): passed in by the trial, so that this module, which the trial uses, does not
# import it back
DryRun = Callable[..., "TrialResult"]


def hand_path(plan: PlanFile, params: dict[str, Any] | None = None, seed: int = 0, *,
              dry_run: DryRun) -> tuple[list[list[Any]], float]:
    """The hand targets of one dry run of `plan` on the floating hand (nominal unless
    `params`; `seed`: the trial's, which draws its finger and arm noise), and the heading it
    ran at. `dry_run`: `trial_record`."""
    rec = PathRecorder()
    res = dry_run(plan, arm="floating", seed=seed, params=params, recorder=rec)
    return rec.path, float(res.params["hand_heading"])  # type: ignore[arg-type]


def reach_along(path: list[list[Any]], hand: Any, angle: float) -> tuple[float, float]:
    """Worst (m, rad) the Panda falls short of `path` turned by `angle`, driven as a trial
    drives it: the start pose solved fully, then two IK iterations per IK tick."""
    arm = KinematicArm.for_hand(hand)
    try:
        first, *rest = path
        arm.reach(turned(first[0], angle), iterations=200)
        arm.max_error_m = arm.max_error_rad = 0.0
        for target, ticks in rest:
            goal = turned(target, angle)
            for _ in range(ticks):
                got = arm.reach(goal)
                if (float(np.abs(got.t - goal.t).max()) < 1e-6
                        and float(np.abs(got.R - goal.R).max()) < 1e-6):
                    break
        return arm.max_error_m, arm.max_error_rad
    finally:
        arm.release()


def choose_heading(plan: PlanFile, params: dict[str, Any] | None = None,
                   candidates: tuple[float, ...] = CANDIDATES, seed: int = 0, *,
                   dry_run: DryRun) -> tuple[float, list[Reach]]:
    """The first of `candidates` (the default first) whose hand path the Panda can follow
    (the path of a dry run with the trial's `params` and `seed`), with the reach measured at
    each heading tried; the default when none can."""
    from vftwin.model.hand import hand_from_record

    hand = hand_from_record(plan.hand_spec)
    path, ran_at = hand_path(plan, params, seed, dry_run=dry_run)
    tried: list[Reach] = []
    for h in candidates:
        r = Reach(h, *reach_along(path, hand, h - ran_at))
        tried.append(r)
        if r.in_reach:
            return h, tried
    return candidates[0], tried


def _given(params: dict[str, Any] | None) -> bool:
    return params is not None and "hand_heading" in params


def setup_event(heading: float, tried: list[Reach]) -> str:
    first = tried[0]
    return (f"{SETUP_EVENT} {math.degrees(heading):+.0f} deg: at "
            f"{math.degrees(first.heading):+.0f} deg the plan's hand path leaves the Panda's "
            f"reach by {first.max_error_m * 1e3:.1f} mm / {math.degrees(first.max_error_rad):.1f}"
            " deg (a dry run on the floating hand, replayed through the arm)")


def run_set_up(run: Callable[[dict[str, Any] | None], TrialResult], plan: PlanFile, arm: str,
               params: dict[str, Any] | None, repeatable: bool, seed: int = 0, *,
               dry_run: DryRun) -> TrialResult:
    """`run(params)` (one trial) with the task set up where the Panda can follow the plan's
    hand path, unless `params` set the heading or the arm is not the kinematic Panda.

    `repeatable`: the trial is run at the default heading and, only if it left the arm's
    reach, again at the heading `choose_heading` finds (most plans: one trial, no dry run).
    Otherwise (a GIF or a window records it) the heading is chosen before the one trial.
    The path is the plan's own (open loop) even when `run` re-plans, from a dry run with the
    trial's `params` and `seed` (the seed draws the finger and arm noise: with seed 0 instead,
    a noisy campaign trial of `curved/1` measured its path in reach while the trial left it by
    88 mm at the pivot and dropped the object). `dry_run`: `run_trial` (see `DryRun`). A
    trial set up elsewhere
    reports the wall time of all of it (the discarded run and the dry run included)."""
    if arm not in SET_UP_ARMS or _given(params):
        return run(params)
    t0 = time.perf_counter()
    if repeatable:
        res = run(params)
        if res.arm_reach is None or res.arm_reach.in_reach:
            return res
        heading, tried = choose_heading(plan, params, seed=seed, dry_run=dry_run)
    else:
        heading, tried = choose_heading(plan, params, seed=seed, dry_run=dry_run)
        res = None
    if heading == DEFAULT_HEADING:
        return res if res is not None else run(params)
    res = run({**(params or {}), "hand_heading": heading})
    return res.model_copy(update={"events": [setup_event(heading, tried), *res.events],
                                  "wall_time_s": round(time.perf_counter() - t0, 3)})
