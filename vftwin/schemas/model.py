"""Planner model file (schema vftwin-model/1): a named set of the model's rules.

A model names which rule each part of the transition model follows (the rotation's landing,
the closed chain) and which physics constraints it switches off; the planner's `--model NAME`
reads `vftwin/data/models/NAME.json`. `reference` is the paper's model (docs/model.md), `physics`
the one the twin's physics agrees with (docs/model.md, "Named models").
"""


from typing import Literal

from pydantic import Field

from vftwin.schemas.base import FreeText, Label, Name, Record

MODEL_SCHEMA = "vftwin-model/1"


class ModelRulesRecord(Record):
    rotation_landing: Literal["rolling", "reference"] = Field(
        description="where a rotation puts d: `reference` d +- l (docs/model.md §3), `rolling` "
        "from the two corners the object rolls about, which do not move on the pads")
    closed_chain: Literal["reference", "touching"] = Field(
        description="which point of its face the sliding pad touches when the fingers are not "
        "parallel: `reference` the proximal corner (docs/model.md), `touching` the end of the "
        "pad's overlap with the face that really touches (vftwin/model/kinematics.py)")


class ModelFile(Record):
    schema_: Literal["vftwin-model/1"] = Field(alias="schema")
    name: Name
    description: FreeText = ""
    rules: ModelRulesRecord
    disabled_constraints: list[Label] = Field(
        default_factory=list,
        description="constraints (by name) this model switches off; the user's "
        "--disable-constraint adds to them")
