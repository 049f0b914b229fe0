"""vftwin-regrasp's planner half (entry point group `vftwin`): the primitives `regrasp_ccw`
and `regrasp_cw` (model in `model.py`) and the heuristic `unfold-regrasp`."""

from __future__ import annotations

import vftwin
from vftwin_regrasp.model import REGRASPS, UnfoldRegrasp


@vftwin.hookimpl
def vftwin_register_primitives(register) -> None:
    for r in REGRASPS:
        register(r)


@vftwin.hookimpl
def vftwin_register_heuristics(register) -> None:
    register(UnfoldRegrasp())
