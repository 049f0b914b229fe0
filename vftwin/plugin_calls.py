"""Calling into a plugin: whatever it raises (but our own errors) is a plugin failure, exit 4;
so is a result of the wrong kind (`plugin_number`) and a call that does not return in time.

The watchdog (`watchdog(deadline)`, armed by the planner for its time limit) cuts off a plugin
call still running GRACE_S after the deadline: in the main thread a SIGALRM timer raises
`PluginTimeout` inside the call, and the function that made the call (a *call site*,
registered with `call_site`) turns it into a PluginError naming the plugin and its hook. The
timer only interrupts a plugin (code outside vftwin/, or in vftwin/plugins_builtin/, that a
call site called) busy for GRACE_S or longer: anywhere else it looks again TICK_S later.
Where signals are not available (another thread, a SIGALRM already in use) a call site checks
the deadline after each call instead (`late()`): a call that outlived it is reported when it
returns.
"""

from __future__ import annotations

import math
import numbers
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from types import CodeType, FrameType
from typing import TYPE_CHECKING, Any, TypeVar

from vftwin.errors import PluginError, VftwinError

if TYPE_CHECKING:
    from pydantic import BaseModel

T = TypeVar("T")
F = TypeVar("F", bound=Callable[..., Any])
M = TypeVar("M", bound="BaseModel")

GRACE_S = 0.25  # s: a plugin call still running this long past the time limit is cut off
TICK_S = 0.05  # s: how often the watchdog looks again once the deadline has passed


class PluginTimeout(BaseException):
    """Raised by the watchdog inside a plugin call that outlived the time limit. Not an
    Exception, so that a plugin's own `except Exception` does not swallow it."""


# the functions that call plugins (their code objects), each with how to read from its frame
# when the call it is making began (None: unknown, treated as long ago)
_SITES: dict[CodeType, Callable[[FrameType], float | None]] = {}
_HOST = os.path.dirname(os.path.abspath(__file__)) + os.sep
_BUILTIN_PLUGINS = _HOST + "plugins_builtin" + os.sep


def call_site(began: Callable[[FrameType], float | None]) -> Callable[[F], F]:
    """Mark a function as one that calls plugins and turns `PluginTimeout` into PluginError;
    `began(frame)` reads from its running frame when the current call began."""

    def mark(fn: F) -> F:
        _SITES[fn.__code__] = began
        return fn

    return mark


@dataclass
class _Watch:
    hard: float  # perf_counter time past which a running plugin call is cut off
    limit_s: float | None  # the time limit, for the message
    signals: bool  # SIGALRM armed (else call sites check `late()` after each call)


_watch: _Watch | None = None


def late() -> float | None:
    """The hard deadline call sites must check after each plugin call (no signal watchdog
    here); None when the watchdog interrupts calls itself or none is armed."""
    w = _watch
    return w.hard if w is not None and not w.signals else None


def timed_out(what: str) -> PluginError:
    w = _watch
    limit = f" of {w.limit_s:g} s" if w is not None and w.limit_s is not None else ""
    return PluginError(f"{what} did not return within the time limit{limit}")


def _foreign(code: CodeType) -> bool:
    """Code that is not the host's: a plugin (the built-in ones too) or a library."""
    name = code.co_filename
    return not name.startswith(_HOST) or name.startswith(_BUILTIN_PLUGINS)


def _on_alarm(signum: int, frame: FrameType | None) -> None:
    if _watch is None:
        return
    signal.setitimer(signal.ITIMER_REAL, TICK_S)  # look again, whatever happens now
    now = time.perf_counter()
    callee: FrameType | None = None  # the frame the one examined called
    f = frame
    while f is not None:
        began = _SITES.get(f.f_code)
        # a call site that is calling a plugin (not one of the host's own helpers)
        if began is not None and callee is not None and _foreign(callee.f_code):
            t = began(f)
            if t is None or now - t >= GRACE_S:
                raise PluginTimeout
            return
        callee, f = f, f.f_back


def _signals_usable() -> bool:
    if not hasattr(signal, "setitimer") or threading.current_thread() is not \
            threading.main_thread():
        return False
    handler = signal.getsignal(signal.SIGALRM)
    return handler in (signal.SIG_DFL, signal.SIG_IGN, None) and \
        signal.getitimer(signal.ITIMER_REAL)[0] == 0


@contextmanager
def watchdog(deadline: float | None, limit_s: float | None = None) -> Iterator[None]:
    """Plugin calls made inside are cut off GRACE_S after `deadline` (a time.perf_counter()
    value; None: no deadline). Nested, the earlier deadline holds."""
    global _watch
    outer = _watch
    if deadline is None or (outer is not None and outer.hard <= deadline + GRACE_S):
        yield
        return
    hard = deadline + GRACE_S
    if outer is not None:  # an earlier deadline inside a later one: the same timer, sooner
        _watch = _Watch(hard, limit_s, outer.signals)
        if outer.signals:
            signal.setitimer(signal.ITIMER_REAL, max(hard - time.perf_counter(), 1e-3))
        try:
            yield
        finally:
            _watch = outer
            if outer.signals:
                signal.setitimer(signal.ITIMER_REAL,
                                 max(outer.hard - time.perf_counter(), 1e-3))
        return
    use = _signals_usable()
    _watch = _Watch(hard, limit_s, use)
    previous: Any = None
    if use:
        previous = signal.signal(signal.SIGALRM, _on_alarm)
        signal.setitimer(signal.ITIMER_REAL, max(hard - time.perf_counter(), 1e-3))
    try:
        yield
    finally:
        if use:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)
        _watch = None


@call_site(lambda f: f.f_locals.get("started"))
def plugin_call(what: str, fn: Callable[..., T], *args: Any) -> T:
    """`fn(*args)`; an exception becomes PluginError naming `what` (its traceback kept as the
    cause, shown with VFTWIN_DEBUG=1), and so does a call past the watchdog's deadline."""
    started = time.perf_counter()  # noqa: F841 (the watchdog reads it from this frame)
    try:
        out = fn(*args)
    except VftwinError:
        raise
    except PluginTimeout:
        raise timed_out(what) from None
    except Exception as e:
        raise PluginError(f"{what} raised {type(e).__name__}: {e}") from e
    hard = late()
    if hard is not None and time.perf_counter() > hard:
        raise timed_out(what)
    return out


def plugin_number(what: str, value: Any, *, allow_inf: bool = False, tol: float = 0.0
                  ) -> float:
    """`value` as a float if it is a real number >= 0 (and finite unless `allow_inf`): a cost
    or a heuristic's estimate (`tol`: a rounding error below 0 read as 0). Anything else (a
    bool, a string, None, NaN, a negative number) is the plugin's error, naming `what`."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        x = float(value)
        if x >= -tol and (allow_inf or not math.isinf(x)):
            return max(x, 0.0)
        why = "NaN" if math.isnan(x) else "negative" if x < 0 else "infinite"
        need = "a number >= 0 (inf: no plan continues)" if allow_inf else \
            "a finite number >= 0"
        raise PluginError(f"{what} returned {value!r} ({why}): expected {need}")
    need = "a number >= 0" if allow_inf else "a finite number >= 0"
    raise PluginError(f"{what} returned {value!r} of type {type(value).__name__}: "
                      f"expected {need}")


def plugin_json(what: str, value: Any) -> Any:
    """`value` as a file will hold it (through JSON: what `vftwin simulate` reads);
    PluginError naming `what` when JSON cannot hold it (NaN, inf, objects, keys not strings)."""
    import json

    try:
        return json.loads(json.dumps(value, allow_nan=False))
    except (TypeError, ValueError, RecursionError) as e:
        raise PluginError(f"{what} returned a value the plan file cannot hold: "
                          f"{type(e).__name__}: {e}") from None


def plugin_record(what: str, value: Any, model: type[M], noun: str) -> M:
    """A plugin's result as a `model` record: a record of it (the built-ins') or a mapping
    of its fields (a third-party plugin's), checked through JSON (`plugin_json`) and
    against the schema, as `vftwin simulate` checks the file. The record's set fields are
    the keys the plugin gave. Anything else is the plugin's error, naming `what`; `noun`
    says what the result is ("a command")."""
    from pydantic import BaseModel

    from vftwin.errors import InputError
    from vftwin.schemas.validate import parse

    if isinstance(value, BaseModel):
        value = value.model_dump(by_alias=True, exclude_unset=True)
    elif not isinstance(value, dict):
        raise PluginError(f"{what} returned {type(value).__name__}: expected {noun} (a "
                          f"{model.__name__} record or a mapping of its fields)")
    try:
        return parse(model, plugin_json(what, value), None)
    except InputError as e:
        raise PluginError(f"{what} returned {noun} the twin refuses: {e}") from None
