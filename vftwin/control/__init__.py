"""Closed-loop execution: state estimation from measurement and the re-planning controller.

Used by the twin's closed-loop trials (through the trial's step source) and by a real
robot's driver (`Controller(task, hand).next(measured_state)`, `vftwin next`). Never imports
PyBullet: a robot's computer needs only the planner and the model.
"""

from vftwin.control.controller import Controller, Decision
from vftwin.control.estimate import Estimate, estimate_state

__all__ = ["Controller", "Decision", "Estimate", "estimate_state"]
