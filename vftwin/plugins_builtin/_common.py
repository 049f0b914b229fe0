"""Helpers shared by the built-in primitives."""

from __future__ import annotations

from typing import Any

from vftwin.model.grasp import GraspState
from vftwin.planner.problem import Problem
from vftwin.schemas.plan import StepCommand


def angles_dict(problem: Problem, s: GraspState, fixed: str | None = None) -> dict[str, float]:
    a = problem.angles(s, fixed) or problem.angles(s)
    if a is None:
        return {}
    return {"left": round(a[0], 6), "right": round(a[1], 6)}


def command(
    problem: Problem,
    after: GraspState,
    pads: tuple[str, str],
    control: tuple[str, str],
    arm: dict[str, Any],
    fixed: str | None = None,
    **extra: Any,
) -> StepCommand:
    """The step's command record; `extra`: its rotation, slide or params (as mappings).
    The fields given are the record's set fields: the plan file holds those and no others."""
    return StepCommand.model_validate(
        {
            "pads": {"left": pads[0], "right": pads[1]},
            "control": {"left": control[0], "right": control[1]},
            "finger_angles": angles_dict(problem, after, fixed),
            "arm": arm,
            **extra,
        }
    )


NO_ARM: dict[str, Any] = {"motion": "none"}
