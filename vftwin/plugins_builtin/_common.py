"""Helpers shared by the built-in primitives."""

from __future__ import annotations

from typing import Any

from vftwin.model.grasp import GraspState
from vftwin.planner.problem import Problem
from vftwin.schemas.plan import StepCommand
from vftwin.schemas.trusted import trusted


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
    The fields given are the record's set fields: the plan file holds those and no others.
    Made of the model's values, it is built without validation (vftwin.schemas.trusted),
    but for a state without finger angles, which the record refuses (a plugin error)."""
    angles = angles_dict(problem, after, fixed)
    doc = {
        "pads": {"left": pads[0], "right": pads[1]},
        "control": {"left": control[0], "right": control[1]},
        "finger_angles": angles,
        "arm": arm,
        **extra,
    }
    return trusted(StepCommand, doc) if angles else StepCommand.model_validate(doc)


NO_ARM: dict[str, Any] = {"motion": "none"}
