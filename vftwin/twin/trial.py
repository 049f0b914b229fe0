"""One trial: a fresh world per call, the plan executed, every step measured and compared.

`run_trial` is what `vftwin simulate --json` prints and what campaigns call. It never prints;
progress goes to the optional callback.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from vftwin.model.hand import Hand, hand_from_record
from vftwin.model.objects import ObjectModel, object_from_record
from vftwin.plugins import check_executors
from vftwin.schemas.measured import MeasuredState
from vftwin.schemas.plan import Overlaps, PlanFile, PlanStep, Snapshot
from vftwin.schemas.trial import RESULT_SCHEMA, Comparison, Final, StepResult, TrialResult
from vftwin.schemas.validate import parse
from vftwin.twin import measure
from vftwin.twin.arms import check_arm
from vftwin.twin.executor import (
    Execution,
    establish_grasp,
    execute_step,
    handover_grasp,
    rests_stably,
)
from vftwin.twin.grasp_frames import SIDES, Pose, object_in_hand, rot_about, snapshot_chain
from vftwin.twin.params import TwinParams
from vftwin.twin.plan_check import PLAN_SCHEMA, check_plan  # noqa: F401 (re-exported)
from vftwin.twin.world import TABLE_CENTRE_XY, World

HAND_XY = (TABLE_CENTRE_XY[0] - 0.1, 0.0)  # m: where the palm centre grasps, world frame

Progress = Callable[[int, int, str], None]


class StepSource(Protocol):
    """Where a trial's steps come from: given the state measured now (a `MeasuredState`
    record, the measured-state format of docs/formats.md), the next plan step to execute (a
    `PlanStep` record; a mapping is validated as one), or None to stop. The open-loop plan is
    one source (`PlanSteps`); the re-planning controller (vftwin/control) another. Called
    inside the trial: the world is paused, not torn down, while the source thinks."""

    def next_step(self, measured: MeasuredState) -> PlanStep | Mapping[str, Any] | None: ...


class PlanSteps:
    """The plan's own steps, in order, whatever is measured (open loop)."""

    def __init__(self, plan: PlanFile) -> None:
        self._steps = iter(plan.steps)

    def next_step(self, measured: MeasuredState) -> PlanStep | None:
        return next(self._steps, None)


def as_step(step: PlanStep | Mapping[str, Any], where: str = "step source") -> PlanStep:
    """A step source's answer as a plan step record (a mapping is validated: InputError)."""
    return step if isinstance(step, PlanStep) else parse(PlanStep, step, where)


def grasp_poses(obj: ObjectModel, start: Snapshot, hand: Hand, params: TwinParams
                ) -> tuple[Pose, Pose]:
    """Hand and object world poses of the `start` grasp (the plan's), object resting on the
    table.

    Hand frame in the world: distal along `params.hand_heading` about the vertical from +x
    (0: away from the robot; the default -90 deg: from the side), n_h up, the whole grasp
    turned about the table centre with it.
    """
    up = np.array([0, 0, 1.0])
    R_hw = rot_about(up, params.hand_heading - np.pi / 2)
    # the object flat on the pad the start's chain fixes it to (the left unless only the
    # right chain holds it): placed flat on the left at a right chain's angles, the right pad
    # closed onto it elsewhere and the start was not the plan's (issue 9: the large prism's
    # cw rolls from such starts landed the torque pad 5-12 mm off, their mirror images not)
    oh = object_in_hand(obj, start, hand, align=snapshot_chain(obj, start, hand))
    oh = Pose(oh.R, oh.t + np.asarray(params.grasp_offset, dtype=float))
    R_ow = R_hw @ oh.R
    verts = (obj.vertices - obj.centroid) * params.size_scale
    lift = -float((verts @ R_ow.T)[:, 2].min())
    # hand origin so that the palm centre is at HAND_XY
    palm_c = R_hw @ np.array([hand.palm_width / 2, 0.0, 0.0])
    centre = np.array([*TABLE_CENTRE_XY, 0.0])
    t_hw_xy = centre + rot_about(up, params.hand_heading) @ (
        np.array([*HAND_XY, 0.0]) - centre) - palm_c
    t_ow = t_hw_xy + R_hw @ oh.t
    t_ow[2] = lift
    t_hw = t_ow - R_hw @ oh.t
    return Pose(R_hw, t_hw), Pose(R_ow, t_ow)


def _final(obj: ObjectModel, goals: list[str], meas: MeasuredState | None,
           predicted: Snapshot) -> Final:
    """The measured goal overlap at the end, beside the plan's prediction."""
    ov: dict[str, float] = {}
    for side in SIDES:
        f = meas.fingers.side(side) if meas is not None else None
        ov[side] = round(measure.goal_overlap(obj, goals, f.face if f else None,
                                              f.footprint_region if f else None), 4)
    return Final(overlap=Overlaps(**ov), predicted_overlap=predicted.overlap, measured=meas)


@dataclass
class _Run:
    """What a trial has measured so far."""

    start: Comparison | None = None  # the start grasp compared with the plan's
    steps: list[StepResult] = field(default_factory=list)
    last: MeasuredState | None = None
    dropped: bool = False
    drop_step: int | None = None
    drop_reason: str | None = None

    def measured(self, meas: MeasuredState, step: int) -> None:
        self.last = meas
        who = meas.lost_contact()
        if who is not None:
            self.dropped, self.drop_step = True, step
            self.drop_reason = f"lost contact with the {who} pad"


def _place(obj: ObjectModel, start: Snapshot, hand: Hand, tp: TwinParams
           ) -> tuple[Pose, Pose, Pose, bool]:
    """(grasp hand pose, object pose, approach hand pose, handover) of the start."""
    hand_pose, obj_pose = grasp_poses(obj, start, hand, tp)
    handover = not rests_stably(obj, obj_pose.R, tp.size_scale)
    if handover:  # it would topple off its edge: handed over in the air instead
        up = np.array([0.0, 0.0, tp.air_gap])
        hand_pose, obj_pose = Pose(hand_pose.R, hand_pose.t + up), Pose(obj_pose.R,
                                                                         obj_pose.t + up)
        return hand_pose, obj_pose, hand_pose, True
    return hand_pose, obj_pose, Pose(hand_pose.R, hand_pose.t + np.array([0, 0, 0.03])), False


def _execute(ex: Execution, plan: PlanFile, hand: Hand, goals: list[str],
             grasp: tuple[Pose, bool], progress: Progress | None, source: StepSource) -> _Run:
    """Take the start grasp, then run the steps `source` gives until it stops or the object
    drops, measuring after each."""
    world, obj, run = ex.world, ex.world.obj, _Run()
    n = len(plan.steps)
    if progress:
        progress(0, n, "grasp")
    if grasp[1]:
        handover_grasp(ex, plan.start)
    else:
        establish_grasp(ex, plan.start, grasp[0])
    meas = measure.measure_state(world)
    run.start = Comparison.model_validate(
        {**measure.compare(obj, hand, plan.start, meas, goals,
                           align=snapshot_chain(obj, plan.start, hand)), "measured": meas})
    run.measured(meas, -1)
    i = -1
    while not run.dropped:
        answer = source.next_step(meas)
        if answer is None:
            break
        step = as_step(answer)
        i += 1
        n = max(n, i + 1)
        if progress:
            progress(i + 1, n, step.primitive)
        t0 = world.time_s
        execute_step(ex, step)
        meas = measure.measure_state(world)
        cmp = measure.compare(obj, hand, step.after, meas, goals,
                              align=measure.model_align(step))
        run.steps.append(StepResult.model_validate(
            {"index": step.index, "primitive": step.primitive,
             "sim_time_s": round(world.time_s - t0, 6), **cmp, "measured": meas}))
        run.measured(meas, i)
    return run


def _arm_event(arm_reach: dict[str, Any] | None) -> list[str]:
    if arm_reach is None or arm_reach["in_reach"]:
        return []
    return [f"arm: a hand target was out of the Panda's reach by up to "
            f"{arm_reach['max_error_mm']:.1f} mm / {arm_reach['max_error_deg']:.1f} "
            "deg; the hand went where the arm could take it"]


def run_trial(plan: PlanFile, *, arm: str = "panda", seed: int = 0,
              params: dict[str, Any] | None = None, gui: bool = False,
              progress: Progress | None = None,
              recorder: Any | None = None,
              steps: StepSource | None = None) -> dict[str, Any]:
    """Execute `plan` in a fresh PyBullet world and return the measured result: a
    `TrialResult` record (vftwin.schemas.trial, schema vftwin-trial/1) as its JSON document,
    the form campaigns store, `simulate --json` prints and the gate, the atlas and the views
    read. `steps`: where the steps come from after the start grasp (default: the plan's own,
    open loop; vftwin/control re-plans).

    `plan` is a `PlanFile` record: a plan file's document is loaded (and checked, once)
    by `check_plan` at the file boundary. `trial_record` is the same trial as the record.

    On the Panda, unless `params` set `hand_heading`, the task is set up where the arm can
    follow the plan's hand path (vftwin/twin/placement.py): a trial that left the arm's reach
    at the default heading is run again at the first heading in reach, and says so in its
    events. A step source (closed loop) cannot be replayed: its caller repeats the trial."""
    return trial_record(plan, arm=arm, seed=seed, params=params, gui=gui, progress=progress,
                        recorder=recorder, steps=steps).to_json()


def trial_record(plan: PlanFile, *, arm: str = "panda", seed: int = 0,
                 params: dict[str, Any] | None = None, gui: bool = False,
                 progress: Progress | None = None, recorder: Any | None = None,
                 steps: StepSource | None = None) -> TrialResult:
    """`run_trial`'s trial as its `TrialResult` record."""
    if not isinstance(plan, PlanFile):
        raise TypeError(f"a trial runs a PlanFile record, got {type(plan).__name__}: load a "
                        "plan file's document with vftwin.twin.plan_check.check_plan")
    check_arm(arm)
    # before PyBullet starts: every primitive has its executor
    check_executors(plan)
    if steps is not None:
        return _run_trial(plan, arm, seed, params, gui, progress, recorder, steps)
    from vftwin.twin.placement import run_set_up

    return run_set_up(lambda p: _run_trial(plan, arm, seed, p, gui, progress, recorder, None),
                      plan, arm, params, repeatable=recorder is None and not gui, seed=seed,
                      dry_run=trial_record)


def _run_trial(rec: PlanFile, arm: str, seed: int, params: dict[str, Any] | None, gui: bool,
               progress: Progress | None, recorder: Any | None, steps: StepSource | None
               ) -> TrialResult:
    t_wall = time.perf_counter()
    obj = object_from_record(rec.object_spec, rec.object_spec.to_json(), None,
                             "plan object_spec")
    hand_spec = rec.hand_spec.to_json()  # the world builders and TwinParams read documents
    hand = hand_from_record(rec.hand_spec, hand_spec)
    tp = TwinParams.from_dict(seed, hand_spec, params, object_mu=obj.friction)
    goals = list(rec.goals)
    hand_pose, obj_pose, approach, handover = _place(obj, rec.start, hand, tp)
    world = World.build(obj, hand_spec, tp, arm, approach, obj_pose, gui=gui,
                        visuals=gui or recorder is not None)
    ex: Execution | None = None
    run = _Run()
    try:
        if recorder is not None:
            recorder.attach(world)
        ex = Execution(world, rec)
        run = _execute(ex, rec, hand, goals, (hand_pose, handover), progress,
                       steps if steps is not None else PlanSteps(rec))
        if recorder is not None:
            recorder.finish(world, rec, run.last)
    finally:
        sim_time = world.time_s
        arm_reach = world.arm_report()
        world.close()
    events = [*ex.events, *_arm_event(arm_reach)] if ex is not None else []
    result = TrialResult(
        schema=RESULT_SCHEMA, task=rec.task, object=obj.name, arm=arm, seed=seed,
        params=tp.record(), dropped=run.dropped, drop_step=run.drop_step,
        drop_reason=run.drop_reason, start_grasp="handover" if handover else "from_table",
        events=events, arm_reach=arm_reach, n_steps=len(rec.steps),
        executed_steps=len(run.steps), start=run.start, steps=run.steps,
        final=_final(obj, goals, run.last, rec.steps[-1].after if rec.steps else rec.start),
        sim_time_s=round(sim_time, 6), wall_time_s=round(time.perf_counter() - t_wall, 3))
    return result
