"""Closed-loop twin trials: the controller as the trial's step source.

The twin reads plan files and never imports the planner; this module (outside the twin)
wires the two: `run_closed_loop_trial` runs `vftwin.twin.trial.run_trial` with a
`ControllerSteps` source, so after every primitive the controller sees what the twin
measured and answers with the next step, re-planning when the measurement has left its plan.
"""

from __future__ import annotations

import copy
from typing import Any

from vftwin.control.controller import Controller, ControlSettings
from vftwin.schemas.measured import MeasuredState
from vftwin.schemas.plan import PlanFile, PlanStep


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


def run_closed_loop_trial(plan: dict[str, Any] | PlanFile, *,
                          settings: ControlSettings | None = None, **kwargs: Any
                          ) -> dict[str, Any]:
    """`run_trial` (same keyword arguments) with the re-planning controller seeded by
    `plan`; the result gains `loop: "closed"` and `control` (re-plans, steps, planning time,
    every decision). A plan given as a dict is checked once, here."""
    from vftwin.twin.placement import run_set_up
    from vftwin.twin.plan_check import check_plan
    from vftwin.twin.trial import run_trial

    rec = plan if isinstance(plan, PlanFile) else check_plan(plan)
    doc = rec.model_dump(mode="json", by_alias=True, exclude_unset=True)

    def run(params: dict[str, Any] | None) -> dict[str, Any]:
        ctl = Controller.from_plan(copy.deepcopy(doc), settings)  # a fresh one per run
        res = run_trial(rec, steps=ControllerSteps(ctl), **{**kwargs, "params": params})
        res["loop"] = "closed"
        res["control"] = control_record(ctl, res.get("sim_time_s"))
        return res

    # set up where the Panda can follow the plan's hand path, as an open-loop trial is
    repeatable = kwargs.get("recorder") is None and not kwargs.get("gui")
    return run_set_up(run, rec, str(kwargs.get("arm", "panda")), kwargs.get("params"),
                      repeatable, seed=int(kwargs.get("seed", 0)), dry_run=run_trial)


def closed_loop_job(payload: dict[str, Any]) -> dict[str, Any]:
    """A campaign worker's closed-loop trial (payload as vftwin.campaign.jobs.twin_trial)."""
    res = run_closed_loop_trial(payload["plan"], arm=payload["arm"], seed=payload["seed"],
                                params=payload["params"])
    res["control"].pop("decisions", None)  # per-step details stay with `vftwin simulate`
    return res
