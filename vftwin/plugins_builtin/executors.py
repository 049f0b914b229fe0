"""The twin half of the nine built-in primitives: each one's executor, registered through
`vftwin_register_executors` by its "module:function" path in `twin_executors.py` (imported
on the first step that needs it), as a third-party plugin's twin half is.

The twin builds its registry from the twin halves alone (`vftwin.plugins.twin_registry`):
this module imports neither the planner halves (`slides.py`, `rotations.py`, `moves.py`,
`pivot.py`) nor the planner, nor PyBullet. The names are the planner halves' primitives'
(a test checks both halves name the same nine).
"""

from __future__ import annotations

from vftwin.hookspecs import hookimpl
from vftwin.plugin_types import StepExecutor

MODULE = "vftwin.plugins_builtin.twin_executors"
# executor function in MODULE -> the primitives it executes
EXECUTORS: dict[str, tuple[str, ...]] = {
    "slide": ("slide_left_up", "slide_left_down", "slide_right_up", "slide_right_down"),
    "rotate": ("rotate_cw", "rotate_ccw"),
    "move": ("move_up", "move_down"),
    "pivot": ("pivot",),
}


@hookimpl
def vftwin_register_executors(register) -> None:
    for function, primitives in EXECUTORS.items():
        for name in primitives:
            register(StepExecutor(name, f"{MODULE}:{function}"))
