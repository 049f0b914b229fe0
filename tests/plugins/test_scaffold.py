"""`vftwin plugins new` for heuristics, constraints and strategies: the generated distribution
installs and its own tests pass as generated (the primitive kind: test_fresh_venv.py); bad
input is one clear line and exit 2."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.planner.helpers import run_cli, run_json
from tests.plugins.conftest import ROOT, pip_target


@pytest.mark.parametrize("kind", ["heuristic", "constraint", "strategy"])
def test_generated_plugin_passes_its_own_tests(kind, tmp_path, capsys):
    name = f"my_{kind}"
    rc, made = run_json(capsys, ["plugins", "new", name, "--kind", kind, "--dir", str(tmp_path)])
    assert rc == 0
    pkg = tmp_path / f"vftwin-my-{kind}"
    assert made["path"] == str(pkg)
    module = (pkg / f"vftwin_my_{kind}" / "__init__.py").read_text()
    assert "FILL IN" in module and "@vftwin.hookimpl" in module
    assert f'{name} = "vftwin_my_{kind}"' in (pkg / "pyproject.toml").read_text()
    site = tmp_path / "site"
    pip_target(pkg, site)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(site), str(ROOT)]))
    env.pop("VFTWIN_PLUGINS")
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"],
                       cwd=pkg, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:]
    assert "2 passed" in r.stdout


def test_bad_input_is_one_clear_line(tmp_path, capsys):
    cases = [
        (["plugins", "new", "Bad-Name", "--dir", str(tmp_path)], "plugin name 'Bad-Name'"),
        (["plugins", "new", "ok", "--kind", "arm", "--dir", str(tmp_path)],
         "--kind must be one of primitive, heuristic, constraint, strategy"),
        (["plugins", "install", str(tmp_path / "nowhere")], "no such folder"),
        (["plugins", "install", str(tmp_path)], "no pyproject.toml"),
    ]
    for args, message in cases:
        rc, out, err = run_cli(capsys, args)
        assert rc == 2 and message in err and out == "", (args, err)
        assert err.strip().count("\n") == 0
    rc, _, _ = run_cli(capsys, ["plugins", "new", "twice", "--dir", str(tmp_path)])
    assert rc == 0
    rc, _, err = run_cli(capsys, ["plugins", "new", "twice", "--dir", str(tmp_path)])
    assert rc == 2 and "already exists" in err
