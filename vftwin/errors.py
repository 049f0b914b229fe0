"""Errors that the CLI turns into one clear line and a non-zero exit."""

from __future__ import annotations

import sys
from collections.abc import Callable


class VftwinError(Exception):
    """Base class of every error meant for the user (not a bug)."""

    exit_code = 2

    def __init__(self, message: str, where: str | None = None) -> None:
        self.where = where
        super().__init__(f"{where}: {message}" if where else message)


class InputError(VftwinError):
    """A file, an argument or a catalog entry is malformed or inconsistent."""


class NotFoundError(VftwinError):
    """An object, task, region or plugin of that name does not exist."""


class InfeasibleError(VftwinError):
    """A grasp or request that the hand cannot realise."""

    exit_code = 3


class PluginError(VftwinError):
    """A plugin failed to load or raised while it was called."""

    exit_code = 4


def exit_code(prog: str, run: Callable[[], int]) -> int:
    """`run()`'s exit code, or a VftwinError's as one line `PROG: message` on stderr (what a
    script in tools/ returns from its main)."""
    try:
        return run()
    except VftwinError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return e.exit_code
