from __future__ import annotations

import functools
from typing import Any

import pytest


@functools.cache
def _planned(task_id: str) -> dict[str, Any]:
    api = pytest.importorskip("vftwin.planner.api")
    return api.plan(task_id, time_limit=60, model="reference")  # the paper's plans


@pytest.fixture(scope="session")
def planned():
    return _planned
