"""The planner's records built without validation (vftwin.schemas.trusted) are the records
validation makes of the same values: on every paper task's plan, field for field."""

from __future__ import annotations

import pytest
from pydantic import BaseModel

from vftwin.model.catalog import Catalog
from vftwin.model.hand import load_hand
from vftwin.planner import planfile
from vftwin.planner.api import plan
from vftwin.plugins import registry
from vftwin.schemas.hand import HandFile, PalmActuation
from vftwin.schemas.plan import PlanFile, StepCommand
from vftwin.schemas.trusted import trusted

TASKS = Catalog().task_ids()


def same(a: object, b: object, where: str = "plan") -> None:
    """Equal values of equal types, and records with the same set fields, all the way down."""
    assert type(a) is type(b), f"{where}: {type(a).__name__} against {type(b).__name__}"
    if isinstance(a, BaseModel):
        assert a.model_fields_set == b.model_fields_set, where
        for k in type(a).model_fields:
            same(getattr(a, k), getattr(b, k), f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            same(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            same(a[k], b[k], f"{where}[{k!r}]")
    else:
        assert a == b, where


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("model", ["physics", "reference"])
def test_plan_records_equal_their_validated_copies(task: str, model: str) -> None:
    p = plan(task, model=model)
    same(p, PlanFile.model_validate(p.to_json()))


def test_discriminated_union_tuple_and_float_fields() -> None:
    cmd = {
        "pads": {"left": "high", "right": "low"},
        "control": {"left": "position", "right": "torque"},
        "finger_angles": {"left": 1, "right": -0.5},
        "arm": {
            "motion": "pivot",
            "angle": 0.5,
            "stages": [{"name": "lift", "pads": {"left": "high", "right": "high"}}],
        },
    }
    same(trusted(StepCommand, cmd), StepCommand.model_validate(cmd))
    cmd["arm"] = {"motion": "translate", "distance": -0.01}
    same(trusted(StepCommand, cmd), StepCommand.model_validate(cmd))
    pa = {"range": [0.05, 0.09], "speed": 0.01, "force": 40, "step": 0.01}
    same(trusted(PalmActuation, pa), PalmActuation.model_validate(pa))
    spec = load_hand("reference").spec
    same(trusted(HandFile, spec), HandFile.model_validate(spec))


def test_only_built_in_primitives_are_trusted() -> None:
    slide = registry().get("primitive", "slide_left_up")

    class Mine(type(slide)):  # a third-party subclass: its commands are checked
        pass

    assert planfile.built_in(slide)
    assert not planfile.built_in(Mine.__new__(Mine))
