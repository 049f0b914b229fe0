"""Issue 29, a search that always stops: every way a plugin can fail ends the plan with exit 4,
one line naming the plugin and its hook, within the time limit + 2 s, and no plan file.

The faulty plugins are one third-party distribution (an entry point in group `vftwin`, as
tests/planner/test_plugins.py installs them) whose failure is chosen by VFTWIN_FAULT:
`faulty_slide` (a cheaper copy of slide_left_up, so plans use it: its command is asked for),
constraint `faulty_check`, heuristic `faulty_h` (--heuristic faulty_h) and search strategy
`faulty_s` (--search faulty_s).
Most cases run `vftwin` in this process (`cli`: the watchdog's SIGALRM in the main thread, as
in `vftwin plan`); a few run it as a child process, start-up included; `validate` plans in
its campaign worker processes.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from vftwin.plugins import reset_registry

ROOT = Path(__file__).resolve().parents[2]
TASK = "rectangular_prism_small/4"  # solved in 12 slides, 20 ms
LIMIT = 1.0  # s: --time-limit of the hanging cases
SLACK = 2.0  # s: the bound past the time limit

PLUGIN = '''
import math
import os
import time
from dataclasses import dataclass

import pluggy

from vftwin.plugins_builtin.slides import Slide

hookimpl = pluggy.HookimplMarker("vftwin")


def fault(hook):
    """What VFTWIN_FAULT asks `hook` to do instead of its job (None: its job)."""
    f = os.environ.get("VFTWIN_FAULT", "")
    h, _, how = f.partition(":")
    return how if h == hook else None


def misbehave(how):
    if how == "raise":
        raise RuntimeError("deliberately broken")
    if how == "hang":
        time.sleep(3600)
    if how == "spin":
        while True:
            pass


@dataclass(frozen=True)
class FaultySlide(Slide):
    def cost(self, problem):
        how = fault("cost")
        misbehave(how)
        bad = {"nan": math.nan, "negative": -5.0, "string": "1", "none": None, "bool": True,
               "inf": math.inf}
        return bad[how] if how in bad else 0.5 * problem.step_costs[self.family]

    def successor(self, problem, state):
        how = fault("successor")
        misbehave(how)
        if how == "nonstate":
            return (state.grasp, state.d_left, state.d_right, state.z)
        return super().successor(problem, state)

    def command(self, problem, before, after):
        how = fault("command")
        misbehave(how)
        # a mapping of the record's fields, as a third-party primitive may return
        cmd = super().command(problem, before, after).model_dump(exclude_unset=True)
        if how == "unserialisable":
            cmd["params"] = {"handle": object()}
        elif how == "medium":
            cmd["pads"] = {"left": "medium", "right": "high"}
        elif how == "nan":
            cmd["params"] = {"speed": math.nan}
        elif how == "unknown-key":
            cmd["colour"] = "red"
        return cmd


class FaultyCheck:
    name = "faulty_check"
    description = "allows everything, or fails as VFTWIN_FAULT says"
    default_enabled = True
    uses_last_action = False

    def check(self, problem, parent, action, child, parent_action):
        how = fault("check")
        misbehave(how)
        return 42 if how == "nonstr" else None


class FaultyH:
    name = "faulty_h"
    description = "zero, or fails as VFTWIN_FAULT says"
    admissible = False

    def make(self, problem):
        how = fault("make")
        misbehave(how)
        if how == "nonfunc":
            return 3.0

        def h(s, a, pa):
            how = fault("h")
            misbehave(how)
            bad = {"nan": math.nan, "negative": -1.0, "string": "0", "none": None,
                   "inf": math.inf}
            return bad[how] if how in bad else 0.0

        return h


class FaultyS:
    name = "faulty_s"
    description = "A*, or fails as VFTWIN_FAULT says"
    optimal_with_admissible = True

    def priority(self, g, h, weight):
        how = fault("priority")
        misbehave(how)
        bad = {"nan": math.nan, "string": "x"}
        return bad[how] if how in bad else g + h


@hookimpl
def vftwin_register_strategies(register):
    register(FaultyS())


@hookimpl
def vftwin_register_primitives(register):
    if fault("cost") or fault("successor") or fault("command"):
        register(FaultySlide("faulty_slide", "left", 1))


@hookimpl
def vftwin_register_constraints(register):
    if fault("check"):
        register(FaultyCheck())


@hookimpl
def vftwin_register_heuristics(register):
    register(FaultyH())
'''


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The faulty plugins as an installed distribution in a throw-away folder."""
    site = tmp_path_factory.mktemp("fault-site")
    info = site / "faultplug-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: faultplug\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[vftwin]\nfaulty = faultplug\n")
    (site / "faultplug.py").write_text(textwrap.dedent(PLUGIN))
    return site


@pytest.fixture
def faulty(site: Path, monkeypatch: pytest.MonkeyPatch) -> Callable[[str], None]:
    """Install the faulty plugins in this process with VFTWIN_FAULT = the fault."""
    monkeypatch.syspath_prepend(str(site))
    monkeypatch.setenv("VFTWIN_PLUGINS", "faulty")

    def choose(fault: str) -> None:
        monkeypatch.setenv("VFTWIN_FAULT", fault)
        reset_registry()

    return choose


# (VFTWIN_FAULT, extra arguments, what the error line must say)
PRIM = "primitive 'faulty_slide'"
HEUR = ["--heuristic", "faulty_h"]
SEARCH = ["--search", "faulty_s"]
STRAT = "strategy 'faulty_s' priority()"
CASES: list[tuple[str, list[str], list[str]]] = [
    ("successor:raise", [], [PRIM, "successor()", "deliberately broken"]),
    ("successor:hang", [], [PRIM, "successor() did not return within the time limit"]),
    ("successor:spin", [], [PRIM, "successor() did not return within the time limit"]),
    ("successor:nonstate", [], [PRIM, "successor() returned (", "expected a GraspState"]),
    ("cost:raise", [], [PRIM, "cost() raised RuntimeError"]),
    ("cost:hang", [], [PRIM, "cost() did not return within the time limit"]),
    ("cost:nan", [], [PRIM, "cost() returned nan (NaN)"]),
    ("cost:negative", [], [PRIM, "cost() returned -5.0 (negative)"]),
    ("cost:string", [], [PRIM, "cost() returned '1' of type str"]),
    ("cost:none", [], [PRIM, "cost() returned None"]),
    ("cost:bool", [], [PRIM, "cost() returned True of type bool"]),
    ("cost:inf", [], [PRIM, "cost() returned inf (infinite)"]),
    ("command:raise", [], [PRIM, "command() raised RuntimeError"]),
    ("command:hang", [], [PRIM, "command() did not return within the time limit"]),
    ("command:unserialisable", [], [PRIM, "command()", "cannot hold", "object"]),
    ("command:nan", [], [PRIM, "command()", "cannot hold", "Out of range float"]),
    ("command:medium", [], [PRIM, "command()", "twin refuses", "pads.left", "medium"]),
    ("command:unknown-key", [], [PRIM, "command()", "twin refuses", "unknown key 'colour'"]),
    ("check:raise", [], ["constraint 'faulty_check' check() raised RuntimeError"]),
    ("check:hang", [], ["constraint 'faulty_check' check() did not return within"]),
    ("check:nonstr", [], ["constraint 'faulty_check' check() returned 42"]),
    ("h:raise", HEUR, ["heuristic 'faulty_h' raised", "deliberately broken"]),
    ("h:hang", HEUR, ["heuristic 'faulty_h'", "did not return within the time limit"]),
    ("h:nan", HEUR, ["heuristic 'faulty_h'", "returned nan (NaN)"]),
    ("h:negative", HEUR, ["heuristic 'faulty_h'", "returned -1.0 (negative)"]),
    ("h:string", HEUR, ["heuristic 'faulty_h'", "returned '0' of type str"]),
    ("h:none", HEUR, ["heuristic 'faulty_h'", "returned None"]),
    ("make:raise", HEUR, ["heuristic 'faulty_h' make() raised RuntimeError"]),
    ("make:hang", HEUR, ["heuristic 'faulty_h' make() did not return within the time limit"]),
    ("make:nonfunc", HEUR, ["heuristic 'faulty_h' make() returned 3.0"]),
    ("priority:raise", SEARCH, [f"{STRAT} raised RuntimeError: deliberately broken"]),
    ("priority:hang", SEARCH, [f"{STRAT} did not return within the time limit"]),
    ("priority:nan", SEARCH, [f"{STRAT} returned nan of type float"]),
    ("priority:string", SEARCH, [f"{STRAT} returned 'x' of type str"]),
]


def _limit(fault: str) -> float:
    return LIMIT if fault.endswith((":hang", ":spin")) else 5.0


@pytest.mark.parametrize(("fault", "extra", "says"), CASES, ids=[c[0] for c in CASES])
def test_plan_with_a_failing_plugin_stops_with_exit_4(
    fault: str, extra: list[str], says: list[str], faulty: Callable[[str], None],
    cli: Callable[..., tuple[int, str, str]], tmp_path: Path,
) -> None:
    faulty(fault)
    out = tmp_path / "plan.json"
    limit = _limit(fault)
    t = time.perf_counter()
    code, stdout, stderr = cli("plan", TASK, "--time-limit", limit, "-o", out, *extra)
    took = time.perf_counter() - t
    assert code == 4, (code, stdout, stderr)
    line = stderr.strip()
    assert line.startswith("error: ") and "\n" not in line and "Traceback" not in line, stderr
    for s in says:
        assert s in line, (s, line)
    assert took < limit + SLACK, took
    assert not out.exists()  # nothing written


def test_the_same_plugins_behaving_plan_as_usual(faulty: Callable[[str], None],
                                                 cli: Callable[..., tuple[int, str, str]]
                                                 ) -> None:
    """The faults are what the cases above see: the same plugins without one plan, and
    the faulty slide is used (so its command is asked for); a heuristic's inf is no fault."""
    faulty("cost:fine")
    code, out, err = cli("plan", TASK, "--time-limit", 5, "--json")
    assert code == 0, err
    assert "faulty_slide" in out
    faulty("check:fine")
    code, out, err = cli("plan", TASK, "--time-limit", 5, "--heuristic", "faulty_h")
    assert code == 0, err
    faulty("h:inf")  # a heuristic's inf is its proof that no plan continues: allowed
    code, out, err = cli("plan", TASK, "--time-limit", 5, "--heuristic", "faulty_h")
    assert code == 3 and "lower bound is infinite at the start" in err, (code, out, err)


def _vftwin(site: Path, fault: str, *args: object) -> tuple[subprocess.CompletedProcess, float]:
    env = dict(os.environ, VFTWIN_PLUGINS="faulty", VFTWIN_FAULT=fault,
               PYTHONPATH=os.pathsep.join((str(site), str(ROOT))))
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "vftwin.cli.main", *map(str, args)],
                       capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    return r, time.perf_counter() - t


def test_plan_processes_with_a_hanging_plugin_end_in_time(site: Path, tmp_path: Path) -> None:
    """Whole `vftwin plan` processes: a hang ends within the time limit + 2 s of what a
    process failing at once (a NaN cost, found before the search) takes, its start-up."""
    took: dict[str, float] = {}
    for fault in ("cost:nan", "successor:hang", "h:hang"):
        extra = HEUR if fault.startswith("h:") else []
        out = tmp_path / f"{fault.replace(':', '-')}.json"
        r, took[fault] = _vftwin(site, fault, "plan", TASK, "--time-limit", 2, "-o", out,
                                 *extra)
        assert r.returncode == 4, r.stderr
        assert ("faulty_h" if extra else "faulty_slide") in r.stderr
        assert fault == "cost:nan" or "did not return within the time limit of 2 s" in r.stderr
        assert not out.exists()
    for fault in ("successor:hang", "h:hang"):
        assert took[fault] < 2 + SLACK + took["cost:nan"], took


VALIDATE_CASES = [
    ("cost:nan", [], [PRIM, "cost() returned nan"]),
    ("successor:hang", [], [PRIM, "successor() did not return within the time limit"]),
    ("check:raise", [], ["constraint 'faulty_check' check() raised RuntimeError"]),
    ("command:medium", [], [PRIM, "command()", "twin refuses", "medium"]),
    ("h:hang", HEUR, ["heuristic 'faulty_h'", "did not return within the time limit"]),
]


def test_validate_with_a_failing_plugin_stops_with_exit_4(site: Path, tmp_path: Path) -> None:
    """`vftwin validate` plans in its worker processes (vftwin/campaign/jobs.py, the same
    `vftwin.planner.api.plan` as `vftwin plan`); a plugin failure there ends the campaign
    with exit 4 naming the plugin, and writes no plan. A hang ends within the planning time
    limit + 2 s of what a campaign failing at once takes (its own start-up: the parent and a
    spawned worker process each importing vftwin, about 1.3 s on an idle machine)."""
    took: dict[str, float] = {}
    for fault, extra, says in VALIDATE_CASES:
        out = tmp_path / fault.replace(":", "-")
        r, took[fault] = _vftwin(site, fault, "validate", TASK, "--trials", 1, "--workers", 1,
                                 "--noise", "nominal", "--plan-time-limit", LIMIT, "--out",
                                 out, *extra)
        assert r.returncode == 4, (fault, r.returncode, r.stdout[-2000:], r.stderr[-2000:])
        line = r.stderr.strip().splitlines()[-1]
        assert line.startswith(f"error: planning {TASK}: "), (fault, line)
        for s in says:
            assert s in line, (fault, s, line)
        plans = out / "plans"
        assert not plans.exists() or not any(plans.iterdir())
    for fault, t in took.items():
        if fault.endswith(":hang"):
            assert t < LIMIT + SLACK + took["cost:nan"], took


def test_without_signals_a_late_call_is_reported_when_it_returns() -> None:
    """In another thread (no SIGALRM there) the watchdog cannot interrupt a call: the search
    checks the deadline after each one, and a call that outlived it is the plugin's error."""
    from vftwin.errors import PluginError
    from vftwin.planner.api import make_problem, solve

    class Slow:
        name, family, reference_cost, per_metre = "slow_successor", "slide", 1.0, True

        def cost(self, problem: object) -> float:
            return 1.0

        def successor(self, problem: object, state: object) -> None:
            time.sleep(1.0)
            return None

    p = make_problem(TASK)
    p.primitives = [*p.primitives, Slow()]
    t = time.perf_counter()
    with ThreadPoolExecutor(1) as pool:
        fut = pool.submit(solve, p, time_limit=0.3)
        with pytest.raises(PluginError, match="primitive 'slow_successor' successor\\(\\) did "
                                              "not return within the time limit of 0.3 s"):
            fut.result()
    assert time.perf_counter() - t < 0.3 + SLACK
