"""Entry point: `vftwin`. Known errors become one line on stderr and a non-zero exit."""

from __future__ import annotations

import os
import sys

# Importing a command module registers its commands on the groups in app.py.
from vftwin.cli import (  # noqa: E402,F401  # noqa: E402,F401
    authoring_cmds,
    campaign_cmds,
    catalog_cmds,
    plan_cmds,
    plugin_cmds,
    twin_cmds,
    view_cmds,
)
from vftwin.cli.app import app, stderr
from vftwin.errors import VftwinError

DEBUG_ENV = "VFTWIN_DEBUG"


def main(argv: list[str] | None = None) -> int:
    try:
        rv = app(args=argv, prog_name="vftwin", standalone_mode=False)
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
        import click

        if isinstance(e, click.exceptions.Exit):
            return e.exit_code
        if isinstance(e, click.ClickException):
            e.show()
            return e.exit_code
        if isinstance(e, click.exceptions.Abort):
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
