"""Closed-loop twin trials: the controller as the trial's step source.

The twin reads plan files and never imports the planner; this module (outside the twin)
wires the two: `run_closed_loop_trial` runs `vftwin.twin.trial.run_trial` with a
`ControllerSteps` source, so after every primitive the controller sees what the twin
measured and answers with the next step, re-planning when the measurement has left its plan.
"""

from __future__ import annotations

from typing import Any

from vftwin.control.controller import Controller, ControlSettings
from vftwin.schemas.measured import MeasuredState
from vftwin.schemas.plan import PlanFile, PlanStep
from vftwin.schemas.trial import TrialResult


class ControllerSteps:
    """A trial step source (vftwin.twin.trial.StepSource) backed by a `Controller`."""

    def __init__(self, controller: Controller) -> None:
        self.controller = controller

    def next_step(self, measured: MeasuredState) -> PlanStep | None:
        return self.controller.next(measured).step


def control_record(ctl: Controller, sim_time_s: float | None) -> dict[str, Any]:
    """What a closed-loop trial adds to its result (`control`)."""
    out = ctl.summary()
    out["sim_time_s"] = sim_time_s
    return out


def run_closed_loop_trial(plan: PlanFile, *, settings: ControlSettings | None = None,
                          **kwargs: Any) -> dict[str, Any]:
    """`run_trial` (same keyword arguments) with the re-planning controller seeded by
    `plan` (a `PlanFile` record); the result gains `loop: "closed"` and `control` (re-plans,
    steps, planning time, every decision). Its JSON document, as `run_trial`'s."""
    return closed_loop_record(plan, settings=settings, **kwargs).to_json()


def closed_loop_record(plan: PlanFile, *, settings: ControlSettings | None = None,
                       **kwargs: Any) -> TrialResult:
    """`run_closed_loop_trial`'s trial as its `TrialResult` record."""
    from vftwin.twin.placement import run_set_up
    from vftwin.twin.trial import trial_record

    def run(params: dict[str, Any] | None) -> TrialResult:
        # a fresh controller per run, from the plan's document (its memory holds documents)
        ctl = Controller.from_plan(plan.to_json(), settings)
        res = trial_record(plan, steps=ControllerSteps(ctl), **{**kwargs, "params": params})
        return res.model_copy(update={"loop": "closed",
                                      "control": control_record(ctl, res.sim_time_s)})

    # set up where the Panda can follow the plan's hand path, as an open-loop trial is
    repeatable = kwargs.get("recorder") is None and not kwargs.get("gui")
    return run_set_up(run, plan, str(kwargs.get("arm", "panda")), kwargs.get("params"),
                      repeatable, seed=int(kwargs.get("seed", 0)), dry_run=trial_record)


def closed_loop_job(payload: dict[str, Any]) -> dict[str, Any]:
    """A campaign worker's closed-loop trial (payload as vftwin.campaign.jobs.twin_trial:
    the plan is the document the campaign stores, checked here)."""
    from vftwin.twin.plan_check import check_plan

    res = closed_loop_record(check_plan(payload["plan"]), arm=payload["arm"],
                             seed=payload["seed"], params=payload["params"])
    # per-step details stay with `vftwin simulate`
    control = {k: v for k, v in (res.control or {}).items() if k != "decisions"}
    return res.model_copy(update={"control": control}).to_json()
