"""`vftwin` imports only what the command needs (not timed: tools/bench_cli.py times it).

Each check runs the CLI in a fresh interpreter, in-process (`main([...])`), and lists which
heavy libraries and vftwin layers ended up in `sys.modules`. The tables of
vftwin/cli/main.py (`COMMAND_MODULES`, `SHORT_HELP`) are checked against what the command
modules register, so a new module or command cannot be left out of them.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

STATE = Path(__file__).parents[1] / "control" / "data" / "square_prism_2_measured.json"
HEAVY = ("pybullet", "open3d", "trimesh", "matplotlib", "plotly", "scipy", "PIL", "ray")
LAYERS = ("vftwin.twin", "vftwin.authoring", "vftwin.view", "vftwin.campaign", "vftwin.atlas")


def loaded_after(argv: list[str], stdin: str = "") -> tuple[int, list[str]]:
    """Exit code of `vftwin ARGV` run in a fresh interpreter, and the heavy modules it loaded
    (the CLI's own output is discarded)."""
    code = (
        "import contextlib, io, json, sys\n"
        "from vftwin.cli.main import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    rc = main({argv!r})\n"
        f"heavy = {HEAVY!r}; layers = {LAYERS!r}\n"
        "print(json.dumps([rc, sorted(m for m in sys.modules if m.split('.')[0] in heavy\n"
        "    or any(m == p or m.startswith(p + '.') for p in layers)\n"
        "    or m in ('rich', 'pydantic', 'numpy', 'numpy.ma', 'pluggy'))]))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], input=stdin, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rc, mods = json.loads(r.stdout.strip().splitlines()[-1])
    return rc, mods


def test_help_imports_no_command_module() -> None:
    rc, mods = loaded_after(["--help"])
    assert rc == 0
    # Not even numpy, pydantic, rich or pluggy: the help is light data in main.py.
    assert mods == []


def test_plan_imports_neither_the_twin_nor_authoring() -> None:
    rc, mods = loaded_after(["plan", "rectangular_prism_small/3", "--model", "reference",
                             "--json"])
    assert rc == 0
    assert "numpy" in mods and "pydantic" in mods  # it did plan
    assert [m for m in mods if m.split(".")[0] in HEAVY] == []
    assert [m for m in mods if m.startswith(LAYERS)] == []
    assert "rich" not in mods  # --json prints with json alone
    assert "numpy.ma" not in mods  # np.unique(axis=0) imports it: geometry.unique_rows


def test_a_plans_table_is_printed_without_rich() -> None:
    """The plan's summary and steps are plain text (vftwin.cli.app.text_table): printing them
    loads no rich (tens of ms of the process), and the table has every step."""
    rc, mods = loaded_after(["plan", "rectangular_prism_small/1", "--model", "reference"])
    assert rc == 0 and "rich" not in mods and "numpy.ma" not in mods


def test_the_plan_table_lines_up_its_columns() -> None:
    from vftwin.cli.app import text_table

    out = text_table(("#", "primitive"), [("1", "slide_left_down"), ("10", "pivot")])
    head, rule, *rows = out.splitlines()
    assert head == "#   primitive" and rule == "--  ---------------"
    assert rows == ["1   slide_left_down", "10  pivot"]


def test_next_imports_no_twin() -> None:
    rc, mods = loaded_after(["next", "square_prism/2", "--state", str(STATE)])
    assert rc == 0
    assert [m for m in mods if m.split(".")[0] in HEAVY] == []
    assert [m for m in mods if m.startswith(LAYERS)] == []


def test_simulate_help_imports_no_pybullet() -> None:
    rc, mods = loaded_after(["simulate", "--help"])
    assert rc == 0
    assert "pybullet" not in mods


def _registered() -> dict[str, list[str]]:
    """Top-level name -> the modules whose functions it runs (a group: its subcommands')."""
    from vftwin.cli.app import app
    from vftwin.cli.main import import_commands

    import_commands()
    out: dict[str, list[str]] = {}
    for info in app.registered_commands:
        assert info.callback is not None
        name = info.name or info.callback.__name__.replace("_", "-")
        out.setdefault(name, []).append(info.callback.__module__)
    for group in app.registered_groups:
        assert group.name and group.typer_instance
        mods = [c.callback.__module__ for c in group.typer_instance.registered_commands
                if c.callback is not None]
        out[group.name] = list(dict.fromkeys(mods))
    return out


def test_the_command_table_lists_every_command_and_its_modules() -> None:
    from vftwin.cli.main import COMMAND_MODULES

    registered = _registered()
    assert sorted(registered) == sorted(COMMAND_MODULES), (
        "vftwin/cli/main.py COMMAND_MODULES must list every top-level command and group")
    for name, mods in registered.items():
        missing = sorted({m.rsplit(".", 1)[-1] for m in mods} - set(COMMAND_MODULES[name]))
        assert not missing, f"COMMAND_MODULES[{name!r}] must also name {missing}"
    listed = {m for mods in COMMAND_MODULES.values() for m in mods}
    on_disk = {p.stem for p in (Path(__file__).parents[2] / "vftwin" / "cli").glob("*_cmds.py")}
    assert on_disk <= listed, f"command modules missing from COMMAND_MODULES: {on_disk - listed}"


def test_short_help_is_each_commands_own() -> None:
    from vftwin.cli.main import COMMAND_MODULES, SHORT_HELP, command

    full = command()
    assert list(SHORT_HELP) == list(COMMAND_MODULES)
    for name, text in SHORT_HELP.items():
        assert full.commands[name].get_short_help_str(1000) == text, (
            f"SHORT_HELP[{name!r}] in vftwin/cli/main.py: the first paragraph of its help")


@pytest.mark.parametrize("argv", [["--help"], [], ["objects", "--help"], ["plan", "--help"],
                                  ["next", "--help"], ["nope"]])
def test_lazy_root_says_what_the_whole_tree_says(argv: list[str]) -> None:
    from vftwin.cli.main import command, lazy_command

    def run(cmd: object) -> tuple[str, str]:
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                cmd.main(args=list(argv), prog_name="vftwin", standalone_mode=True)  # type: ignore[attr-defined]
            except SystemExit:
                pass
        return out.getvalue(), err.getvalue()

    lazy_command.cache_clear()
    lazy = run(lazy_command())
    assert lazy == run(command())
    assert any(lazy)


def test_arm_help_is_the_registrys() -> None:
    from vftwin.cli.app import ARM_HELP
    from vftwin.twin.arms import arm_help

    assert ARM_HELP == arm_help()


def _in_fresh_process(code: str, env: dict[str, str] | None = None) -> Any:
    """The JSON the last line of `code` prints, run in a fresh interpreter."""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_the_command_runs_with_the_collector_on_and_the_start_up_frozen() -> None:
    """main() without argv (the console script): the start-up's objects frozen before the
    command runs, the collector on while it runs; main([...]) leaves both as they were."""
    code = (
        "import contextlib, gc, io, json, sys\n"
        "import vftwin.cli.plan_cmds as pc\n"
        "seen = []\n"
        "real = pc.plan\n"
        "def plan(*a, **k):\n"
        "    seen.append([gc.isenabled(), gc.get_freeze_count()])\n"
        "    return real(*a, **k)\n"
        "pc.plan = plan\n"
        "from vftwin.cli.main import main\n"
        "argv = ['plan', 'rectangular_prism_small/3', '--model', 'reference', '--json']\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    rc_args = main(argv)\n"
        "    sys.argv = ['vftwin', *argv]\n"
        "    rc = main()\n"
        "print(json.dumps([rc_args, rc, seen, gc.isenabled()]))\n"
    )
    rc_args, rc, seen, enabled_after = _in_fresh_process(code)
    assert rc_args == rc == 0
    (on_args, frozen_args), (on, frozen) = seen
    assert on_args and frozen_args == 0  # main([...]): nothing paused, nothing frozen
    assert on and frozen > 10_000  # main(): the imports frozen, the collector on again
    assert enabled_after


def test_next_help_imports_no_controller() -> None:
    """`next` imports the controller at start-up (@imports_at_start_up) only to run."""
    rc, mods = loaded_after(["next", "--help"])
    assert rc == 0
    assert [m for m in mods if m.split(".")[0] == "numpy"] == []
    from vftwin.cli.main import lazy_command

    cb = lazy_command().commands["next"].callback
    assert "vftwin.control.controller" in getattr(cb, "_start_up_imports", ())


def test_a_plan_builds_only_the_records_it_uses(tmp_path: Path) -> None:
    """Record classes build their validators on first use (pydantic defer_build): a
    one-action plan from a warm disk cache builds none: the plan's own records
    (vftwin.schemas.trusted) and the shipped model file are made without validation."""
    code = (
        "import contextlib, io, json\n"
        "from pydantic import BaseModel\n"
        "from vftwin.cli.main import main\n"
        "from vftwin.schemas.base import OpenRecord, Record\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    rc = main(['plan', 'rectangular_prism_small/3', '--model', 'reference', "
        "'--json'])\n"
        "def subclasses(c):\n"
        "    for s in c.__subclasses__():\n"
        "        yield s\n"
        "        yield from subclasses(s)\n"
        "classes = {c for base in (Record, OpenRecord) for c in subclasses(base)}\n"
        "built = sorted(c.__name__ for c in classes if c.__pydantic_complete__)\n"
        "print(json.dumps([rc, len(classes), built]))\n"
    )
    # a cache folder of its own, filled by the first process: what the session's holds
    # depends on the tests before (tests/planner/test_disk_cache.py covers those cases)
    env = os.environ | {"VFTWIN_CACHE_DIR": str(tmp_path / "cache")}
    _in_fresh_process(code, env)  # the first plan fills the disk cache (it validates the files)
    rc, n, built = _in_fresh_process(code, env)
    assert rc == 0 and n > 20
    assert built == [], built
