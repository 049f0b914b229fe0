"""The twin reads plan files and never imports the planner, checked at run time: a fresh
process runs a real trial (a plan file with a slide and a move, nominal, on the floating hand)
and no planner module, no planner half of a built-in plugin, no search or heuristic has been
imported by the end of it. (tests/architecture/test_import_rules.py checks the same rule on
the source; this one catches the registry path, which the source rules cannot see.)"""

from __future__ import annotations

import json
import subprocess
import sys

from tests.twin.handplans import make_plan
from vftwin.plugins import BUILTIN_PLUGINS

# the planner, and the built-in plugins' planner halves (primitives' models, constraints,
# heuristics, search strategies, step costs)
FORBIDDEN = ("vftwin.planner", "vftwin.risk", *BUILTIN_PLUGINS)

TRIAL = """
import json, sys
from vftwin.twin.trial import run_trial
from vftwin.twin.plan_check import check_plan
plan = check_plan(json.load(open(sys.argv[1])))
res = run_trial(plan, arm="floating", seed=0)
forbidden = tuple(sys.argv[2:])
print(json.dumps({"executed": res["executed_steps"], "dropped": res["dropped"],
                  "loaded": sorted(m for m in sys.modules
                                   if any(m == f or m.startswith(f + ".") for f in forbidden)),
                  "executors": sorted(m for m in sys.modules if m.startswith("vftwin.plugins"))}))
"""


def test_a_twin_trial_never_imports_the_planner(tmp_path) -> None:
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(make_plan("square_prism", "1", ["slide_left_up", "move_up"])))
    out = subprocess.run(
        [sys.executable, "-c", TRIAL, str(plan), *FORBIDDEN],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    ).stdout
    got = json.loads(out.strip().splitlines()[-1])
    assert got["executed"] == 2 and not got["dropped"]  # the trial really ran both steps
    assert got["loaded"] == []
    assert got["executors"] == [
        "vftwin.plugins",
        "vftwin.plugins_builtin",
        "vftwin.plugins_builtin.executors",
        "vftwin.plugins_builtin.palm_executor",
        "vftwin.plugins_builtin.twin_executors",
    ]


def test_the_checker_would_see_the_planner(tmp_path) -> None:
    """The same probe sees a planner import when there is one (the full registry's)."""
    code = (
        "import sys; from vftwin.plugins import registry; registry(); "
        "print(sorted(m for m in sys.modules if m.startswith('vftwin.planner')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert "vftwin.planner.problem" in out
