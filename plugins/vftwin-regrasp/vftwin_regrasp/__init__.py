"""vftwin-regrasp: put the object down on the table and grasp it again on another face pair.

Registers the primitives `regrasp_ccw` and `regrasp_cw` (model in `model.py`, twin executor in
`twin.py`, loaded only when a trial runs) and the heuristic `unfold-regrasp`.
"""

from __future__ import annotations

import vftwin
from vftwin.plugin_types import StepExecutor
from vftwin_regrasp.model import REGRASPS, UnfoldRegrasp


@vftwin.hookimpl
def vftwin_register_primitives(register) -> None:
    for r in REGRASPS:
        register(r)


@vftwin.hookimpl
def vftwin_register_executors(register) -> None:
    for r in REGRASPS:
        register(StepExecutor(r.name, "vftwin_regrasp.twin:regrasp",
                              "put down, open, lift, turn about the vertical, descend, close"))


@vftwin.hookimpl
def vftwin_register_heuristics(register) -> None:
    register(UnfoldRegrasp())
