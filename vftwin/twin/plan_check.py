"""The plan file's shape, checked before any simulation (and before PyBullet is imported)."""

from __future__ import annotations

from typing import Any

from vftwin.errors import InputError

PLAN_SCHEMA = "vftwin-plan/1"


def check_plan(plan: Any) -> None:
    if not isinstance(plan, dict):
        raise InputError("a plan file must hold a JSON object")
    if plan.get("schema") != PLAN_SCHEMA:
        raise InputError(f"plan schema is {plan.get('schema')!r}, expected {PLAN_SCHEMA!r}")
    for k in ("object_spec", "hand_spec", "start", "steps", "goals"):
        if k not in plan:
            raise InputError(f"plan has no {k!r}")
    if not isinstance(plan["steps"], list):
        raise InputError("plan 'steps' must be a list")
