"""Plugins installed for a test go into a throw-away folder on PYTHONPATH, never into the venv."""

from __future__ import annotations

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
