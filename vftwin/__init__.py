"""vftwin: region-based within-hand manipulation planning and its PyBullet twin.

Plugin authors mark their hook implementations with `@vftwin.hookimpl` (vftwin/hookspecs.py).
"""

from __future__ import annotations

from typing import Any

__all__ = ["hookimpl"]


def __getattr__(name: str) -> Any:
    # `vftwin.hookimpl` on first use: importing the package (every `vftwin` command does)
    # does not load pluggy.
    if name == "hookimpl":
        from vftwin.hookspecs import hookimpl

        return hookimpl
    raise AttributeError(f"module 'vftwin' has no attribute {name!r}")
