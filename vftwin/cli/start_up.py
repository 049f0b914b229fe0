"""The garbage collector during a `vftwin` process's start-up.

Importing the CLI, numpy, pydantic and the planner allocates a few hundred thousand objects
(modules, classes, functions, pydantic's validators), none of them garbage; Python's cyclic
collector, run after every 700 allocations not yet freed, traverses them again and again
(30-80 ms of a one-action `vftwin plan` of about 0.4 s, measured with `gc.callbacks`). So
the process's own command line starts with the collector off; once the command is built and
its arguments parsed, just before the command's function runs, everything allocated so far
is frozen (`gc.freeze()`: moved to the permanent generation, which later collections skip)
and the collector is on again, as in any process: the command itself (a campaign, `vftwin
serve`) runs with it. A command that imports modules inside its function (so that its
`--help` stays light) names them with `@imports_at_start_up(...)`: they are imported just
before the freeze, as part of the start-up. (Keeping the collector off for the whole
command measured slower, not faster, for `plan` and `next`.) `vftwin.cli.main.main` pauses
the collector only for `main()` without arguments (the console script, `python -m vftwin`),
not for callers in a process of their own (tests, `main([...])`).
"""

from __future__ import annotations

import functools
import gc
import importlib
from collections.abc import Callable
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])
IMPORTS = "_start_up_imports"  # the attribute imports_at_start_up sets (wrappers copy it)

_paused = False  # the collector is off because start_up_paused() switched it off


def imports_at_start_up(*modules: str) -> Callable[[F], F]:
    """A command function's decorator: `modules` (what it imports when it runs) are imported
    before its start-up ends, with the collector still paused."""

    def mark(fn: F) -> F:
        setattr(fn, IMPORTS, modules)
        return fn

    return mark


def start_up_paused() -> None:
    """The collector off for the start-up (if it is on)."""
    global _paused
    if gc.isenabled():
        gc.disable()
        _paused = True


def start_up_done() -> None:
    """The start-up's objects frozen and the collector on again, if start_up_paused()
    switched it off (else nothing)."""
    global _paused
    if _paused:
        _paused = False
        gc.freeze()
        gc.enable()


def after_start_up(cmd: Any) -> Any:
    """`cmd` (a click command or group, in place) with each command's function ending the
    start-up before it runs; returns `cmd`."""
    subs = getattr(cmd, "commands", None)
    if subs:
        for sub in subs.values():
            after_start_up(sub)
    elif cmd.callback is not None and not getattr(cmd.callback, "_after_start_up", False):
        cmd.callback = _ending_start_up(cmd.callback)
    return cmd


def _ending_start_up(fn: Callable[..., Any]) -> Callable[..., Any]:
    modules: tuple[str, ...] = getattr(fn, IMPORTS, ())

    @functools.wraps(fn)
    def run(*args: Any, **kwargs: Any) -> Any:
        if _paused:
            for name in modules:
                importlib.import_module(name)
        start_up_done()
        return fn(*args, **kwargs)

    run._after_start_up = True  # type: ignore[attr-defined]
    return run
