"""Closed-loop execution: state estimation from measurement and the re-planning controller.

Used by the twin's closed-loop trials (through the trial's step source) and by a real
robot's driver (`Controller(task, hand).next(measured_state)`, `vftwin next`). Never imports
PyBullet: a robot's computer needs only the planner and the model.
"""

from __future__ import annotations

from vftwin.lazy_exports import lazy_exports

# name -> the module defining it, imported on first use: `vftwin.control.settings` (what the
# CLI reads its defaults from) loads without the controller
_HOMES = {"Controller": "controller", "Decision": "controller", "Estimate": "estimate",
          "estimate_state": "estimate"}
__all__ = list(_HOMES)
__getattr__ = lazy_exports(__name__, _HOMES)
