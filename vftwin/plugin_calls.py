"""Calling into a plugin: whatever it raises (but our own errors) is a plugin failure, exit 4."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from vftwin.errors import PluginError, VftwinError

T = TypeVar("T")


def plugin_call(what: str, fn: Callable[..., T], *args: Any) -> T:
    """`fn(*args)`; an exception becomes PluginError naming `what` (its traceback kept as the
    cause, shown with VFTWIN_DEBUG=1)."""
    try:
        return fn(*args)
    except VftwinError:
        raise
    except Exception as e:
        raise PluginError(f"{what} raised {type(e).__name__}: {e}") from e
