"""Entry point: `vftwin`. Known errors become one line on stderr and a non-zero exit.

Commands are loaded lazily. `COMMAND_MODULES` below says which modules of vftwin/cli register
each top-level command or group (with `@app.command` or `@objects_app.command` etc., as
always); `vftwin NAME ...` imports only NAME's modules and builds only NAME's click command
(vftwin/cli/lazy_group.py), so `vftwin plan` loads neither the twin nor authoring. `SHORT_HELP`
is NAME's line in `vftwin --help`, which therefore imports no command module at all.
A new command module: add its row to `COMMAND_MODULES` (and to an existing group's tuple if
it adds commands to that group) and its line to `SHORT_HELP`; tests/cli/test_startup.py
checks both tables against what the modules register. Command modules keep heavy imports
(numpy, pydantic schemas, the planner, PyBullet, rich) inside the command functions.
`command()` is the whole tree (every module imported), for tests and `CliRunner(app)`.
The process's own command line starts with the garbage collector off until the command's
function runs (vftwin/cli/start_up.py).
"""

from __future__ import annotations

import functools
import importlib
import os
import sys
from typing import Any

import typer
import typer.main

from vftwin.cli.app import stderr
from vftwin.cli.help_format import plain_help
from vftwin.cli.lazy_group import LazyCommands
from vftwin.cli.start_up import after_start_up, start_up_done, start_up_paused
from vftwin.errors import VftwinError

# Top-level name -> the vftwin/cli modules that register it (imported in this order), in
# the order `vftwin --help` lists them.
COMMAND_MODULES: dict[str, tuple[str, ...]] = {
    "validate": ("campaign_cmds",),
    "next": ("control_cmds",),
    "serve": ("control_cmds",),
    "plan": ("plan_cmds",),
    "simulate": ("twin_cmds",),
    "demo": ("twin_cmds",),
    "view": ("view_cmds",),
    "objects": ("authoring_cmds", "catalog_cmds"),
    "tasks": ("authoring_cmds", "catalog_cmds"),
    "regions": ("authoring_cmds",),
    "plugins": ("plugin_cmds",),
    "robot": ("robot_cmds",),
    "calibrate": ("robot_cmds",),
    "design": ("design_cmds",),
}

# Top-level name -> its line in `vftwin --help` (the first paragraph of its help).
SHORT_HELP: dict[str, str] = {
    "validate": "Run N randomised twin trials of each task's plan and report which plans to "
    "trust.",
    "next": "Read a measured state, print the next primitive and its command as one JSON "
    "object.",
    "serve": "Serve `next` over HTTP with the controller kept warm: POST /next, POST /reset.",
    "plan": "Plan a task: the cheapest sequence of primitives moving both contacts into goal "
    "regions.",
    "simulate": "Execute a plan in the PyBullet twin; report predicted vs measured contact "
    "per step.",
    "demo": "Plan a task, simulate it, write plan.json, trial.json, execution.gif, final.png "
    "and view.html (the interactive view of the trial).",
    "view": "Write an interactive, offline HTML view: the object with faces numbered and "
    "regions, a plan step by step (pads, friction states, control modes, contact regions), a "
    "trial's measured contacts beside the predicted ones, or a campaign's verdicts linked to "
    "its plans.",
    "objects": "Objects in the catalog: list, show, create, render.",
    "tasks": "Tasks (start grasp + goal regions) of catalog objects.",
    "regions": "Named regions on an object's faces.",
    "plugins": "Planner plugins: primitives, constraints, heuristics, strategies.",
    "robot": "Robot trial records (vftwin-robot-trials/1): import a lab's results.",
    "calibrate": "Fit the noise profile's physical parameters to robot trials (optuna, SQLite "
    "storage).",
    "design": "Design the hand: sweeps and optimisation over hand-file values.",
}


def import_commands(names: list[str] | None = None) -> None:
    """Import the modules that register `names` (default: every command)."""
    for name in COMMAND_MODULES if names is None else names:
        for module in COMMAND_MODULES[name]:
            importlib.import_module(f"vftwin.cli.{module}")


def _build(name: str) -> Any:
    """The click command (or group) `name` from what its modules registered on `app`."""
    from vftwin.cli.app import app

    import_commands([name])
    for info in app.registered_commands:
        if info.callback is not None and (
                info.name or typer.main.get_command_name(info.callback.__name__)) == name:
            cmd = typer.main.get_command_from_info(
                info, pretty_exceptions_short=app.pretty_exceptions_short,
                rich_markup_mode=app.rich_markup_mode)
            return after_start_up(plain_help(cmd))
    for group in app.registered_groups:
        if group.name == name:
            return after_start_up(plain_help(typer.main.get_group_from_info(
                group, pretty_exceptions_short=app.pretty_exceptions_short,
                suggest_commands=app.suggest_commands, rich_markup_mode=app.rich_markup_mode)))
    return None


@functools.lru_cache(maxsize=1)
def lazy_command() -> Any:
    """The root group with no command built yet; `vftwin NAME` builds NAME alone."""
    from vftwin.cli.app import app

    root = typer.main.get_group(app)
    plain_help(root)  # its own options; then the (unbuilt) commands
    root.commands = LazyCommands(list(COMMAND_MODULES), _build, SHORT_HELP)
    return root


def __getattr__(name: str) -> Any:
    # `from vftwin.cli.main import app` (CliRunner in tests): the app with every command.
    if name == "app":
        from vftwin.cli.app import app

        import_commands()
        return app
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
    """The whole click command tree of `app` (every command module imported), with help in
    click's plain words (built once per process: typer rebuilds the whole tree on every
    call, about 0.1 s)."""
    from vftwin.cli.app import app

    import_commands()
    root = plain_help(typer.main.get_command(app))
    # listed in the table's order, as `vftwin --help` lists them (registration order would
    # depend on which command module some caller imported first)
    root.commands = {**{n: root.commands[n] for n in COMMAND_MODULES if n in root.commands},
                     **root.commands}
    return root


def main(argv: list[str] | None = None) -> int:
    """`vftwin ARGV` (None: the process's command line, its start-up with the collector
    paused); the exit code."""
    if argv is None:
        start_up_paused()
        # pydantic looks for its own plugins (entry points of group "pydantic": a second scan
        # of every installed distribution's metadata, after vftwin's) when it builds its
        # first validator; vftwin's records use none. A value the user set is kept.
        os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    try:
        return _main(argv)
    finally:
        start_up_done()


def _main(argv: list[str] | None) -> int:
    try:
        rv = lazy_command().main(args=argv, prog_name="vftwin", standalone_mode=False)
        if isinstance(rv, int):
            return rv
    except VftwinError as e:
        if os.environ.get(DEBUG_ENV):
            raise
        stderr.print(f"error: {e}", markup=False, soft_wrap=True)
        return e.exit_code
    except SystemExit as e:  # typer.Exit inside standalone_mode=False
        return int(e.code or 0)
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError, FileExistsError,
            PermissionError) as e:  # a path the user gave that cannot be read or written
        if os.environ.get(DEBUG_ENV):
            raise
        where = e.filename2 or e.filename
        stderr.print(f"error: {where}: {e.strerror or e}" if where else f"error: {e}",
                     markup=False, soft_wrap=True)
        return 2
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
