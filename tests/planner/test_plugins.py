"""Plugins: built-ins through the same hooks, an external distribution, blocking, failures."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.planner.helpers import run_cli
from vftwin.errors import PluginError
from vftwin.model.grasp import GraspState
from vftwin.planner.api import make_problem
from vftwin.planner.search import best_first
from vftwin.plugins import BUILTIN_PLUGINS, registry, reset_registry

ROOT = Path(__file__).resolve().parents[2]
PLUGIN = ROOT / "plugins" / "vftwin-goal-faces"


def test_builtins_register_all_kinds():
    reg = registry()
    assert len(reg.names("primitive")) == 11  # the nine of the paper and the actuated palm's two
    assert {"astar", "weighted-astar", "greedy", "dijkstra"} <= set(reg.names("strategy"))
    assert {"unfold", "paper", "zero"} <= set(reg.names("heuristic"))
    assert {"workspace", "nothing_after_pivot", "min_contact_area"} <= set(reg.names("constraint"))
    assert all(reg.source("primitive", n) == "builtin" for n in reg.names("primitive"))
    assert all(m.startswith("vftwin.plugins_builtin.") for m in BUILTIN_PLUGINS)


@pytest.fixture(scope="module")
def installed_plugin(tmp_path_factory):
    """The example plugin installed into a throw-away target folder (not the venv)."""
    target = tmp_path_factory.mktemp("site")
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-deps",
            "--no-build-isolation",
            "--target",
            str(target),
            str(PLUGIN),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    return target


def _vftwin(args: list[str], pythonpath: Path, plugins: str = "all") -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(pythonpath), VFTWIN_PLUGINS=plugins)
    return subprocess.run(
        [sys.executable, "-m", "vftwin.cli.main", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
    )


def test_external_plugin_is_listed_and_plans(installed_plugin):
    r = _vftwin(["plugins", "list", "--json"], installed_plugin)
    assert r.returncode == 0, r.stderr
    rows = {(p["kind"], p["name"]): p for p in json.loads(r.stdout)["plugins"]}
    assert ("heuristic", "goal-faces") in rows and ("primitive", "hold") in rows
    assert rows[("heuristic", "goal-faces")]["source"].startswith("vftwin-goal-faces 0.1.0")
    r = _vftwin(
        ["plan", "rectangular_prism_small/4", "--heuristic", "goal-faces", "--json"],
        installed_plugin,
    )
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["status"] == "solved" and out["cost"] == 12.0 and out["heuristic"] == "goal-faces"


def test_a_one_module_plugin_gives_the_twin_its_executors(installed_plugin):
    """vftwin-goal-faces has one module in group `vftwin` and no `vftwin.twin` entry point:
    the twin registry loads that module and takes only its executors (as before)."""
    from tests.plugins.conftest import twin_probe

    got = twin_probe(installed_plugin)
    assert list(got["executors"]) == ["hold"]
    assert got["executors"]["hold"].startswith("vftwin-goal-faces 0.1.0 (entry point goal_faces)")
    assert got["modules"] == ["vftwin_goal_faces"]


def test_blocking_external_plugins(installed_plugin):
    r = _vftwin(["plugins", "list", "--json"], installed_plugin, plugins="none")
    names = {p["name"] for p in json.loads(r.stdout)["plugins"]}
    assert "goal-faces" not in names and "unfold" in names
    r = _vftwin(
        ["plan", "rectangular_prism_small/4", "--heuristic", "goal-faces"],
        installed_plugin,
        plugins="none",
    )
    assert r.returncode != 0 and "no heuristic named 'goal-faces'" in r.stderr


PLUGIN_HEAD = 'import pluggy\nhookimpl = pluggy.HookimplMarker("vftwin")\n'


def _fake_dist(tmp_path: Path, body: str) -> Path:
    """A minimal installed distribution with an entry point in group vftwin: its module the
    plugin `body` below the lines that make `hookimpl`."""
    site = tmp_path / "site"
    (site / "badplug-0.1.dist-info").mkdir(parents=True)
    (site / "badplug-0.1.dist-info" / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: badplug\nVersion: 0.1\n"
    )
    (site / "badplug-0.1.dist-info" / "entry_points.txt").write_text("[vftwin]\nbad = badplug\n")
    (site / "badplug.py").write_text(PLUGIN_HEAD + textwrap.dedent(body))
    return site


def test_plugin_that_fails_to_load(tmp_path):
    site = _fake_dist(tmp_path, "raise RuntimeError('boom at import')\n")
    r = _vftwin(["plan", "rectangular_prism_small/1"], site)
    assert r.returncode == 4
    assert "failed to load" in r.stderr and "boom at import" in r.stderr
    assert r.stderr.strip().count("\n") == 0 and "Traceback" not in r.stderr


def test_plugin_heuristic_that_raises(tmp_path):
    site = _fake_dist(
        tmp_path,
        """
        class Bad:
            name = "bad"; description = ""; admissible = False
            def make(self, problem):
                def h(s, a, pa):
                    raise ZeroDivisionError("bad heuristic")
                return h
        @hookimpl
        def vftwin_register_heuristics(register):
            register(Bad())
    """,
    )
    r = _vftwin(["plan", "rectangular_prism_small/4", "--heuristic", "bad"], site)
    assert r.returncode == 4 and "heuristic 'bad' raised" in r.stderr
    assert "bad heuristic" in r.stderr


def test_plugin_with_unknown_hook(tmp_path):
    site = _fake_dist(
        tmp_path,
        """
        @hookimpl
        def vftwin_register_nothing(register):
            pass
    """,
    )
    r = _vftwin(["plugins", "list"], site)
    assert r.returncode == 4 and "unknown hook" in r.stderr


def test_duplicate_name_is_refused(tmp_path):
    site = _fake_dist(
        tmp_path,
        """
        class Again:
            name = "astar"; description = ""; optimal_with_admissible = True
            def priority(self, g, h, w):
                return g
        @hookimpl
        def vftwin_register_strategies(register):
            register(Again())
    """,
    )
    r = _vftwin(["plugins", "list"], site)
    assert r.returncode == 4 and "already registered by builtin" in r.stderr


def test_primitive_that_raises_is_reported():
    class Boom:
        name, family = "boom", "slide"

        def cost(self, problem):
            return 1.0

        def successor(self, problem, state: GraspState):
            raise ValueError("kaput")

    p = make_problem("rectangular_prism_small/4")
    p.primitives = [*p.primitives, Boom()]
    reg = registry()
    with pytest.raises(PluginError, match="primitive 'boom' raised.*kaput"):
        best_first(p, reg.get("heuristic", "zero").make(p), reg.get("strategy", "astar"))


def test_a_constraint_with_families_is_asked_about_those_primitives_only():
    class Counting:
        uses_last_action = False

        def __init__(self, name, families=None):
            self.name, self.asked, self.refuses = name, set(), families is not None
            if families is not None:
                self.families = families

        def check(self, problem, parent, action, child, parent_action):
            self.asked.add(action)
            return "refused" if self.refuses and action.startswith("rotate") else None

    rot, every = Counting("only_rotations", frozenset({"rotate"})), Counting("every")
    p = make_problem("square_prism/1")
    p.constraints = [*p.constraints, every, rot]
    reg = registry()
    r = best_first(p, reg.get("heuristic", "zero").make(p), reg.get("strategy", "astar"))
    assert rot.asked == {"rotate_ccw", "rotate_cw"}
    assert {"slide_left_up", "move_up", "rotate_cw"} <= every.asked
    # its cuts count as any constraint's, and the plan has no rotation
    assert r.stats["pruned_by"]["only_rotations"] > 0
    assert not any(a.startswith("rotate") for a in r.actions)


def test_switching_off_nothing_after_pivot(capsys):
    rc, out, _ = run_cli(
        capsys, ["plan", "square_prism/3", "--disable-constraint", "nothing_after_pivot", "--json"]
    )
    doc = json.loads(out)
    assert rc == 0 and doc["status"] == "solved" and doc["cost"] <= 38.0
    reset_registry()
