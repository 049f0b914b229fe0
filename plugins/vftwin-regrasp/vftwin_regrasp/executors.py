"""vftwin-regrasp's twin half (entry point group `vftwin.twin`): the executor of both
regrasps, by path into `twin.py`. The twin loads this module alone, not the planner half
(`__init__.py`, `model.py`)."""

from __future__ import annotations

import vftwin
from vftwin.plugin_types import StepExecutor

PRIMITIVES = ("regrasp_ccw", "regrasp_cw")  # model.py's REGRASPS (a test checks)


@vftwin.hookimpl
def vftwin_register_executors(register) -> None:
    for name in PRIMITIVES:
        register(
            StepExecutor(
                name,
                "vftwin_regrasp.twin:regrasp",
                "put down, open, lift, turn about the vertical, descend, close",
            )
        )
