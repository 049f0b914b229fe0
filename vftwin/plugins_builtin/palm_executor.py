"""The actuated palm's twin half: the executor of `palm_widen` / `palm_narrow` (issue 33).

It reads the step's command only (pads, control modes, finger angles, `params.palm_width`)
and drives the palm's prismatic joint (vftwin/twin/description.py) at the hand file's speed
and force while the position finger turns to its planned angle and the torque finger keeps
the grip; the object moves by contact forces only. Imports no planner.
"""

from __future__ import annotations

from vftwin.hookspecs import hookimpl
from vftwin.plugin_types import StepExecutor
from vftwin.schemas.plan import PlanStep

PALM_PRIMITIVES = ("palm_widen", "palm_narrow")


def palm_step(ex, step: PlanStep) -> None:  # noqa: ANN001 (an Execution: twin/executor.py)
    from vftwin.twin.executor import SIDES, FingerCommand

    params = step.params or {}
    width = float(params["palm_width"])
    torques = {s: ex.grip_torque(s) for s in SIDES}  # read before the pads switch
    ex.set_pads(step.pads.left, step.pads.right)
    control = step.control.by_side()
    start = {s: ex.finger_angle(s) for s in SIDES}
    prev = ex.planned_angles or step.finger_angles
    # the plan's change of the angles, from wherever the fingers are (as a slide does)
    goal = {s: start[s] + step.finger_angles.side(s) - prev.side(s) for s in SIDES}

    def update(s: float) -> None:  # s: the share of the palm's travel (constant speed)
        for side in SIDES:
            if control[side] == "torque":
                ex.command_finger(side, FingerCommand("torque", torque=torques[side]))
            else:
                th = start[side] + s * (goal[side] - start[side])
                ex.command_finger(side, FingerCommand("position", th))

    reached = ex.drive_palm(width, update)
    if abs(reached - width) > 1e-3:
        ex.note(f"palm reached {reached * 1e3:.1f} mm of {width * 1e3:.1f} mm")


@hookimpl
def vftwin_register_executors(register) -> None:
    for name in PALM_PRIMITIVES:
        register(
            StepExecutor(
                name,
                "vftwin.plugins_builtin.palm_executor:palm_step",
                "drive the palm's prismatic joint one step, both pads high",
            )
        )
