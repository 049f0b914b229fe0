"""Usage errors exit 2 in click's words with the usage line; bad option values name the
option; plugin failures exit 4 and keep their cause for VFTWIN_DEBUG=1."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest

from tests.planner.helpers import run_cli
from vftwin.errors import PluginError
from vftwin.plugins import Entry, registry


def test_unknown_option(capsys) -> None:
    rc, out, err = run_cli(capsys, ["plan", "square_prism/1", "--bogus"])
    assert (rc, out) == (2, "")
    assert err == ("Usage: vftwin plan [OPTIONS] [TASK_ID]\n"
                   "Try 'vftwin plan --help' for help.\n\n"
                   "Error: No such option: --bogus\n")  # fmt: skip


def test_unknown_command(capsys) -> None:
    rc, out, err = run_cli(capsys, ["objects", "lst"])
    assert (rc, out) == (2, "")
    assert err == ("Usage: vftwin objects [OPTIONS] COMMAND [ARGS]...\n"
                   "Try 'vftwin objects --help' for help.\n\n"
                   "Error: No such command 'lst'. Did you mean 'list'?\n")  # fmt: skip


def test_bad_option_value(capsys) -> None:
    rc, out, err = run_cli(capsys, ["plan", "--weight", "heavy"])
    assert (rc, out) == (2, "")
    assert err.startswith("Usage: vftwin plan [OPTIONS] [TASK_ID]\n")
    # the reason's words are typer's (0.28: "'heavy' is not a valid float."; 0.29 says it
    # with pydantic's words): one line naming the option and the value's kind
    last = err.splitlines()[-1]
    assert last.startswith("Error: Invalid value for '--weight': ")
    assert "float" in last or "number" in last
    assert err.count("\n") == 4


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["validate", "--trials", "0"], "Invalid value for '--trials': 0 is not allowed: must be "
         "at least 1"),
        (["validate", "--workers", "0"], "Invalid value for '--workers': 0 is not allowed: must "
         "be at least 1"),
        (["validate", "--weight", "-1"], "Invalid value for '--weight': -1.0 is not allowed: "
         "must be greater than 0"),
        (["simulate", "plan.json", "--seed", "-5"], "Invalid value for '--seed': -5 is not "
         "allowed: must be at least 0"),
        (["plan", "--time-limit", "-1"], "Invalid value for '--time-limit': -1.0 is not allowed: "
         "must be greater than 0"),
        (["plan", "--node-budget", "0"], "Invalid value for '--node-budget': 0 is not allowed: "
         "must be at least 1"),
    ],
)
def test_out_of_range_values_name_the_option(capsys, args: list[str], message: str) -> None:
    rc, out, err = run_cli(capsys, args)
    assert (rc, out) == (2, "")
    assert err.splitlines()[-1] == f"Error: {message}"


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["validate", "--search", "bogus"],
         "error: --search 'bogus' is not known (known: astar, weighted-astar, greedy, dijkstra)"),
        (["validate", "--heuristic", "nope"],
         "error: --heuristic 'nope' is not known (known: unfold, paper, zero)"),
        (["validate", "--strategy", "nope"],
         "error: --search 'nope' is not known (known: astar, weighted-astar, greedy, dijkstra)"),
        (["validate", "--fail-on", "never"], "error: --fail-on must be one of check, avoid, "
         "not 'never'"),
    ],
)
def test_validate_checks_planner_options_before_running(capsys, tmp_path, args, line) -> None:
    out_dir = tmp_path / "c"
    rc, out, err = run_cli(capsys, args + ["--out", str(out_dir)])
    assert (rc, out) == (2, "")
    assert err.strip().splitlines()[-1] == line
    assert not out_dir.exists()  # nothing ran, nothing was written


def test_strategy_is_a_hidden_alias_of_search(capsys) -> None:
    _, out, _ = run_cli(capsys, ["validate", "--help"])
    assert "--search" in out and "--strategy" not in out


def test_missing_catalog_folder_is_an_error(capsys, tmp_path) -> None:
    missing = tmp_path / "nope"
    for args in (["objects", "list"], ["plan", "square_prism/1"], ["tasks", "list"]):
        rc, out, err = run_cli(capsys, args + ["--catalog", str(missing)])
        assert (rc, out) == (2, "")
        assert err == f"error: catalog folder {missing} (from --catalog) does not exist\n"


def test_infeasible_plan_file_is_refused_by_simulate(capsys, tmp_path) -> None:
    plan = tmp_path / "p.json"
    rc, _, _ = run_cli(capsys, ["plan", "rectangular_prism_large/2", "-o", str(plan)])
    assert rc == 3
    doc = json.loads(plan.read_text())
    assert doc["status"] == "infeasible" and doc["steps"] == []
    rc, out, err = run_cli(capsys, ["simulate", str(plan)])
    assert (rc, out) == (3, "")
    assert err == (f"error: {plan}: the plan is 'infeasible' with 0 steps: nothing to "
                   "simulate\n")  # fmt: skip


class _Raising:
    """A built-in primitive whose `cost()` or `command()` raises (a broken plugin)."""

    def __init__(self, inner: Any, broken: str) -> None:
        self._inner, self._broken = inner, broken

    def __getattr__(self, name: str) -> Any:
        attr = getattr(self._inner, name)
        if name == self._broken:
            def boom(*args: Any, **kw: Any) -> Any:
                raise RuntimeError(f"{name} is broken")
            return boom
        return attr


@pytest.mark.parametrize("broken", ["cost", "command"])
def test_a_plugin_raising_is_a_plugin_error(capsys, monkeypatch, broken: str) -> None:
    prims = registry().entries["primitive"]
    for name, e in list(prims.items()):
        prims[name] = Entry(e.kind, name, _Raising(e.obj, broken), e.source, e.module)
    rc, out, err = run_cli(capsys, ["plan", "square_prism/1"])
    assert (rc, out) == (4, "")
    assert err.startswith("error: primitive ") and err.endswith(
        f"{broken}() raised RuntimeError: {broken} is broken\n")
    monkeypatch.setenv("VFTWIN_DEBUG", "1")
    from vftwin.cli.main import main

    with pytest.raises(PluginError) as info:
        main(["plan", "square_prism/1"])
    assert isinstance(info.value.__cause__, RuntimeError)  # the plugin's own traceback


def test_help_is_in_plain_words(capsys) -> None:
    from vftwin.cli.main import command

    def walk(cmd: Any, path: list[str]) -> Any:
        yield path
        for name, sub in (getattr(cmd, "commands", None) or {}).items():
            yield from walk(sub, path + [name])

    for path in walk(command(), []):
        rc, out, _ = run_cli(capsys, path + ["--help"])
        assert rc == 0
        assert not re.search(r"<[a-z][\w\[\] ]*>|\{\w+\}", out), path  # <int range>, {name}
        listing = out.split("Commands:")[-1] if "Commands:" in out else ""
        assert not any(line.rstrip().endswith("...") for line in listing.splitlines()), path
        for entry in re.split(r"\n  (?=-)", out.split("Options:")[-1]):
            assert entry.count("default:") <= 1, (path, entry)  # a default is printed once
            assert not ("default:" in entry and re.search(r"\[x[<>]=", entry)), (path, entry)
    _, out, _ = run_cli(capsys, ["plan", "--help"])
    flat = " ".join(out.split())
    assert "--time-limit FLOAT" in flat and "the best partial plan [default: (none)]" in flat


def test_help_points_at_the_model_doc(capsys) -> None:
    root = Path(__file__).resolve().parents[2]
    assert (root / "docs" / "model.md").is_file()
    for args in (["plan", "--help"], ["tasks", "add", "--help"]):
        _, out, _ = run_cli(capsys, args)
        assert "docs/model.md" in out
        assert "shared/design" not in out
