from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import pytest


@functools.cache
def _planned(task_id: str) -> dict[str, Any]:
    """The paper model's plan of a task, planned in a process of its own with the disk cache
    off: the twin's tests must not depend on what earlier tests left in a process's planner
    caches or in the session's disk cache (in a full run one such plan once came back without
    the rotation and pivot it has when planned alone; not yet explained, see the issue note)."""
    pytest.importorskip("vftwin.planner.api")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "plan.json"
        env = {**os.environ, "VFTWIN_CACHE": "off"}
        proc = subprocess.run(
            [sys.executable, "-m", "vftwin", "plan", task_id, "--model", "reference",
             "--time-limit", "60", "--json", "-o", str(out)],
            capture_output=True, text=True, env=env, check=False)
        if not out.exists():
            raise AssertionError(f"planning {task_id} failed: {proc.stderr.strip()}")
        return json.loads(out.read_text())


@pytest.fixture(scope="session")
def planned():
    return _planned
