"""Entry point: `vftwin`. Known errors become one line on stderr and a non-zero exit."""

from __future__ import annotations

import functools
import os
import sys
from typing import Any

import typer
import typer.main

# Importing a command module registers its commands on the groups in app.py.
from vftwin.cli import (  # noqa: F401
    authoring_cmds,
    campaign_cmds,
    catalog_cmds,
    control_cmds,
    design_cmds,
    plan_cmds,
    plugin_cmds,
    twin_cmds,
    view_cmds,
)
from vftwin.cli.app import app, stderr
from vftwin.cli.help_format import plain_help
from vftwin.errors import VftwinError

DEBUG_ENV = "VFTWIN_DEBUG"


def _click_exception_types() -> tuple[type[BaseException], ...]:
    """ClickException of the click typer raises from: recent typer bundles its own copy
    (`typer._click`), older ones use click itself."""
    types: list[type[BaseException]] = []
    try:
        from typer._click.exceptions import ClickException  # type: ignore[import-not-found]

        types.append(ClickException)
    except ImportError:
        pass
    try:
        import click

        types.append(click.ClickException)
    except ImportError:
        pass
    return tuple(types)


@functools.lru_cache(maxsize=1)
def command() -> Any:
    """The click command tree of `app`, with help in click's plain words (built once per
    process: typer rebuilds the whole tree on every call, about 0.1 s)."""
    return plain_help(typer.main.get_command(app))


def main(argv: list[str] | None = None) -> int:
    try:
        rv = command().main(args=argv, prog_name="vftwin", standalone_mode=False)
        if isinstance(rv, int):
            return rv
    except VftwinError as e:
        if os.environ.get(DEBUG_ENV):
            raise
        stderr.print(f"error: {e}", markup=False, soft_wrap=True)
        return e.exit_code
    except SystemExit as e:  # typer.Exit inside standalone_mode=False
        return int(e.code or 0)
    except KeyboardInterrupt:
        stderr.print("interrupted", markup=False)
        return 130
    except Exception as e:  # click usage errors and the like
        if isinstance(e, typer.Exit):
            return int(e.exit_code)
        if isinstance(e, _click_exception_types()):
            # Usage errors are the user's: click's own words, the usage line, exit 2.
            e.show()  # type: ignore[attr-defined]
            return int(e.exit_code)  # type: ignore[attr-defined]
        if isinstance(e, typer.Abort):
            stderr.print("aborted", markup=False)
            return 1
        if os.environ.get(DEBUG_ENV):
            raise
        stderr.print(
            f"error: internal error {type(e).__name__}: {e} (set {DEBUG_ENV}=1 for the traceback)",
            markup=False,
            soft_wrap=True,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
