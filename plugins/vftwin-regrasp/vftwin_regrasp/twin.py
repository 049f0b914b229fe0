"""The twin's executor of a regrasp, through vftwin's executor API only (`Execution`).

Put the object down (pads high), open both fingers, rise clear of the object, turn about the
vertical to the pose that holds the object, where it is now sensed, as the step's after-state
says, come down, close (left to its planned angle, right by torque). The object is never
touched by anything but the pads and the table.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def regrasp(twin: Any, step: Any) -> None:
    """`step` is the plan step record (vftwin.schemas.plan.PlanStep); this primitive's own
    data (`open`, `clearance`, `turn_angle_deg`) is in `step.params`."""
    from vftwin.twin.executor import FingerCommand, Pose

    p = step.params or {}
    open_ = float(p.get("open", 0.3))
    clearance = float(p.get("clearance", 0.01))
    twin.to_table()
    # let go: both pads high, fingers open by position
    th = {s: twin.finger_angle(s) for s in ("left", "right")}
    twin.drive_fingers({"left": th["left"] + open_, "right": th["right"] - open_},
                       {"left": "position", "right": "position"}, 0.4)
    twin.run(0.2)
    # rise clear of the object's top (sensed pose), turn to the new grasp above it, descend
    op = twin.object_pose()
    top = float(op.apply(twin.obj.vertices - twin.obj.centroid)[:, 2].max())
    rise = max(0.0, top + clearance - (twin.hand_target or twin.hand_pose()).t[2]) + 0.03
    twin.translate_hand(np.array([0.0, 0.0, rise]), 0.6)
    after = step.after
    goal = twin.hand_pose_for(after)
    target = after.finger_angles.by_side()
    twin.drive_fingers({"left": target["left"] + open_, "right": target["right"] - open_},
                       {"left": "position", "right": "position"}, 0.4)
    twin.move_hand(Pose(goal.R, goal.t + np.array([0.0, 0.0, rise])), 1.5)
    twin.move_hand(goal, 0.8)
    twin.run(0.1)
    # close as the start grasp does: the left to its angle, then the right by torque
    twin.drive_fingers({"left": target["left"], "right": target["right"] - open_},
                       {"left": "position", "right": "position"}, 0.4)
    twin.drive_fingers(target, {"left": "position", "right": "torque"}, 0.8, speed=0.5)
    twin.command_finger("left", FingerCommand("position", target["left"]))
    twin.run(0.3)
    twin.on_table = True
    twin.note(f"step {step.index}: regrasp turned the hand "
              f"{float(p.get('turn_angle_deg', 0.0)):.0f} deg, rose {rise * 1e3:.0f} mm")
