"""The typer application, its groups and the options every command shares."""

from __future__ import annotations

import difflib
import functools
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from vftwin.cli.lazy_group import LazyRoot

if TYPE_CHECKING:
    from rich.console import Console

    from vftwin.model.catalog import Catalog


class _LazyConsole:
    """A rich `Console` made on first use: `vftwin --help` and `vftwin next` never load rich."""

    def __init__(self, **kwargs: Any) -> None:
        self._kwargs = kwargs
        self._console: Console | None = None

    def __getattr__(self, name: str) -> Any:
        return getattr(self.real(), name)

    def __enter__(self) -> Any:
        return self.real().__enter__()

    def __exit__(self, *exc: Any) -> None:
        self.real().__exit__(*exc)

    def line(self, text: str) -> None:
        """One line of plain text (no markup), written without loading rich when nothing has
        loaded it yet (a plan's table and its file's name: tens of ms of a `vftwin plan`),
        else through the console, so that lines stay in order."""
        if self._console is not None:
            self._console.print(text, markup=False, highlight=False, soft_wrap=True)
            return
        stream = sys.stderr if self._kwargs.get("stderr_console") else sys.stdout
        stream.write(text + "\n")
        stream.flush()

    def real(self) -> Console:
        """The rich Console itself (to hand to rich: Progress(console=...))."""
        if self._console is None:
            from rich.console import Console

            kwargs = dict(self._kwargs)
            if not kwargs.pop("stderr_console", False):
                # Not a terminal (a pipe, a file, a test): wide enough that tables are not cut.
                kwargs["width"] = None if sys.stdout.isatty() else 120
            else:
                kwargs["stderr"] = True
            self._console = Console(**kwargs)
        return self._console


def text_table(headers: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A table of plain text: columns padded to their widest cell, a rule under the header."""
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h)
              for i, h in enumerate(headers)]

    def fmt(cells: Sequence[str]) -> str:
        return "  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip()
    return "\n".join([fmt(headers), "  ".join("-" * w for w in widths),
                      *(fmt(r) for r in rows)])


stdout: Any = _LazyConsole(highlight=False)
stderr: Any = _LazyConsole(stderr_console=True, highlight=False)


# what every group shares: help when called bare, no completion, errors as one line, plain help
GROUP_SETTINGS: dict[str, Any] = {"no_args_is_help": True, "add_completion": False,
                                  "pretty_exceptions_enable": False, "rich_markup_mode": None}


def make_group(help_text: str, cls: type | None = None) -> typer.Typer:
    """One factory for every typer group, so all share the same settings."""
    return typer.Typer(help=help_text, cls=cls, **GROUP_SETTINGS)


# The root builds its commands on demand (vftwin/cli/main.py, "Commands are loaded lazily").
app = make_group("Plan and validate within-hand manipulation for a variable-friction hand.",
                 cls=LazyRoot)
objects_app = make_group("Objects in the catalog: list, show, create, render.")
tasks_app = make_group("Tasks (start grasp + goal regions) of catalog objects.")
regions_app = make_group("Named regions on an object's faces.")
plugins_app = make_group("Planner plugins: primitives, constraints, heuristics, strategies.")
app.add_typer(objects_app, name="objects")
app.add_typer(tasks_app, name="tasks")
app.add_typer(regions_app, name="regions")
app.add_typer(plugins_app, name="plugins")

# Shared options, declared once.
CatalogOpt = Annotated[
    list[Path] | None,
    typer.Option(
        "--catalog",
        metavar="DIR",
        help="Extra catalog folder (repeatable); also VFTWIN_CATALOG. Searched before your "
        "own objects and the shipped objects/.",
    ),
]
DisableConstraintOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--disable-constraint",
        metavar="NAME",
        help="Switch off a default constraint by name (repeatable), e.g. nothing_after_pivot; "
        "`vftwin plugins list` names them.",
    ),
]
ModelOpt = Annotated[
    str | None,
    typer.Option(
        "--model",
        metavar="NAME",
        help="Planner model (vftwin/data/models/NAME.json): physics (default), reference "
        "(the paper's) or physics-touching; docs/model.md, \"Named models\".",
    ),
]
# Where twin trials run: "pool" (docs/architecture.md keeps "executor" for the twin's
# primitive executors); --executor, the option's old name, still works and is not shown.
PoolOpt = Annotated[str, typer.Option(
    "--pool", help="Where the trials run: local (a process pool) or ray.")]
PoolAliasOpt = Annotated[str | None, typer.Option("--executor", hidden=True)]


def chosen_pool(pool: str, executor: str | None, address: str | None = None) -> str:
    """The pool named by --pool (or its old name --executor), checked: one line if unknown,
    and --address only with ray."""
    from vftwin.campaign.runner import POOLS
    from vftwin.errors import InputError

    name = executor if executor is not None else pool
    flag = "--executor" if executor is not None else "--pool"
    if name not in POOLS:
        raise InputError(f"{flag} must be one of {', '.join(POOLS)}, not {name!r}")
    if address and name != "ray":
        raise InputError(f"--address is for {flag} ray")
    return name


JsonOpt = Annotated[
    bool, typer.Option("--json", help="Print exactly one JSON object on stdout, nothing else.")
]
# `simulate` and `validate` (in every trial)
ClosedLoopOpt = Annotated[bool, typer.Option(
    "--closed-loop", help="Re-plan from the measured state after every primitive "
    "(vftwin/control): the controller chooses each next step.")]


@functools.lru_cache(maxsize=1)
def _catalog_class() -> type:
    """The catalog as the commands see it: a mistyped object name gets a "did you mean"
    (made on first use: `vftwin --help` does not load the model)."""
    from vftwin.errors import NotFoundError
    from vftwin.model.catalog import Catalog

    class CommandCatalog(Catalog):
        def load(self, name: str) -> Any:
            try:
                return super().load(name)
            except NotFoundError as e:
                near = difflib.get_close_matches(name, self.names(), n=1)
                if not near or not str(e).startswith("no object"):
                    raise
                raise NotFoundError(f"no object {name!r} in the catalog: did you mean "
                                    f"{near[0]}? (`vftwin objects list` shows what there is)"
                                    ) from None

        def task(self, task_id: str) -> Any:
            if "/" not in task_id and task_id in self.names():  # an object's name: its tasks
                ids = (", ".join(self.task_ids(task_id))
                       or f"none yet: `vftwin tasks add {task_id}`")
                raise NotFoundError(f"task id {task_id!r} must look like OBJECT/TASK; "
                                    f"{task_id}'s tasks: {ids}")
            return super().task(task_id)

    return CommandCatalog


def catalog(dirs: list[Path] | None, must_exist: bool = True) -> Catalog:
    return _catalog_class()(dirs or [], must_exist=must_exist)


def output_file(path: Path | None, option: str, example: str) -> None:
    """An output file the user named must not be a folder (atomic writes replace files)."""
    from vftwin.errors import InputError

    if path is not None and path.is_dir():
        raise InputError(f"{option} {path} is a folder: name a file, e.g. {path / example}")


def known_task(task_id: str, dirs: list[Path] | None) -> None:
    """A task id the planner will find, checked first by the commands' catalog, which names
    the nearest thing for the usual slips: an object's name alone (its tasks listed), a
    mistyped object ("did you mean")."""
    catalog(dirs).task(task_id)


# The built-in arm drivers (vftwin/twin/arms.py `arm_help()`, which imports PyBullet), as
# light data for the --arm help texts; tests/cli/test_startup.py checks the two agree.
ARM_HELP = ("panda (hand on the Franka Panda, kinematic arm), panda-dynamic (the arm's joint "
            "servos simulated too, slower) or floating (the hand's base driven directly)")

# The hand, d, z, the primitives, the goal test, costs and limits, for help texts to point at.
MODEL_DOC = "docs/model.md"


def at_least(minimum: float, *, above: bool = False) -> Any:
    """A typer callback: the option's value must be >= minimum (> with above); None passes.

    A bad value is a usage error naming the option (exit 2), like any other click error.
    """

    def check(param: typer.CallbackParam, value: Any) -> Any:
        if value is not None and (value <= minimum if above else value < minimum):
            bound = f"greater than {minimum:g}" if above else f"at least {minimum:g}"
            raise typer.BadParameter(f"{value} is not allowed: must be {bound}", param=param)
        return value

    return check


def emit_json(obj: Any) -> None:
    sys.stdout.write(json.dumps(obj, indent=1, default=_json_default) + "\n")
    sys.stdout.flush()


def _json_default(o: Any) -> Any:
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def version_text() -> str:
    """'vftwin 0.1.0 (Python 3.x, /path/to/vftwin)': the installed distribution's version."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    try:
        v = version("vftwin")
    except PackageNotFoundError:
        v = "unknown (not installed)"
    return f"vftwin {v} (Python {platform.python_version()}, {Path(__file__).parents[1]})"


def _version(value: bool) -> None:
    if value:
        sys.stdout.write(version_text() + "\n")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: Annotated[bool, typer.Option(
        "--version", help="Print vftwin's version and exit.", is_eager=True,
        callback=_version)] = False,
) -> None:
    """Plan and validate within-hand manipulation for a variable-friction hand."""
