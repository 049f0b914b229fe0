"""Fixtures of the closed-loop tests: one short plan, planned once per session."""

from __future__ import annotations

import functools
from typing import Any

import pytest

TASK = "square_prism/2"  # 12 steps, about 1 s of wall time in the twin


@functools.cache
def _plan() -> dict[str, Any]:
    from vftwin.planner.api import plan

    return plan(TASK, time_limit=60).to_json()  # the plan file's document


@pytest.fixture
def plan_doc() -> dict[str, Any]:
    import copy

    return copy.deepcopy(_plan())

