"""PyBullet's "pybullet build time" banner never reaches the user's terminal."""

from __future__ import annotations

import subprocess
import sys


def _stderr(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=True).stderr  # fmt: skip


def test_pybullet_prints_a_banner_by_itself() -> None:
    assert "pybullet build time" in _stderr("import pybullet")  # what there is to hide


def test_the_twin_imports_pybullet_without_it() -> None:
    assert _stderr("import vftwin.twin.trial, pybullet; print('ok')") == ""
