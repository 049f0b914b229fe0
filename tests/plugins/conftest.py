"""Plugins installed for a test go into a throw-away folder on PYTHONPATH, never into the venv."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
REGRASP = ROOT / "plugins" / "vftwin-regrasp"


def pip_target(src: Path, target: Path) -> None:
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                        "--no-build-isolation", "--target", str(target), str(src)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def vftwin(args: list[str], pythonpath: Path | None, plugins: str = "all",
           cwd: Path = ROOT, timeout: float = 300) -> subprocess.CompletedProcess:
    env = dict(os.environ, VFTWIN_PLUGINS=plugins, MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join(str(p) for p in (pythonpath, ROOT) if p)
    return subprocess.run([sys.executable, "-m", "vftwin.cli.main", *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=timeout)


@pytest.fixture(scope="session")
def regrasp_site(tmp_path_factory) -> Path:
    target = tmp_path_factory.mktemp("regrasp-site")
    pip_target(REGRASP, target)
    return target


# what a fresh process's twin registry holds from external plugins, and which plugin and
# planner modules building it imported
TWIN_PROBE = (
    "import json, sys; from vftwin.plugins import twin_registry; r = twin_registry(); "
    "print(json.dumps({'executors': {n: e.source for n, e in r.entries['executor'].items() "
    "if e.source != 'builtin'}, 'modules': sorted(m for m in sys.modules if m.startswith("
    "('vftwin_regrasp', 'vftwin_goal_faces', 'vftwin.planner')))}))"
)


def twin_probe(pythonpath: Path, plugins: str = "all") -> dict:
    env = dict(os.environ, VFTWIN_PLUGINS=plugins,
               PYTHONPATH=os.pathsep.join(str(p) for p in (pythonpath, ROOT)))
    r = subprocess.run([sys.executable, "-c", TWIN_PROBE], capture_output=True, text=True,
                       env=env, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)
