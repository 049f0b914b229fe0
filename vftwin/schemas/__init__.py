"""One typed schema per file format, used by every reader and as the records the code passes.

    ObjectFile       objects/<name>/object.json        vftwin-object/1
    HandFile         vftwin/data/hands/<name>.json     vftwin-hand/1
    ModelFile        vftwin/data/models/<name>.json    vftwin-model/1
    PlanFile         plan files (PlanStep, StepCommand, Snapshot)   vftwin-plan/1
    TrialResult      `vftwin simulate --json`          vftwin-trial/1
    MeasuredState    per step of a trial result (and a robot driver's report)
    NoiseFile        noise profiles                    vftwin-noise/1
    CampaignSettings campaign.json                     vftwin-campaign/1
    CampaignTrial    one line of trials.jsonl          vftwin-campaign-trial/1
    RobotRecord      one line of a robot trials file   vftwin-robot-trials/1

`parse(Model, data, where)` validates and raises InputError in one line. JSON Schema files
generated from these models live in docs/schemas/ (`python -m vftwin.schemas` rewrites them).
"""

from __future__ import annotations

from vftwin.schemas.campaign import CampaignSettings, CampaignTrial
from vftwin.schemas.hand import HandFile
from vftwin.schemas.measured import MeasuredState
from vftwin.schemas.model import ModelFile
from vftwin.schemas.noise import NoiseFile
from vftwin.schemas.object import ObjectFile
from vftwin.schemas.plan import PlanFile, PlanStep, Snapshot, StepCommand
from vftwin.schemas.robot import RobotRecord
from vftwin.schemas.trial import TrialResult
from vftwin.schemas.validate import parse

# file name in docs/schemas/ -> model
FILE_SCHEMAS = {
    "object.schema.json": ObjectFile,
    "hand.schema.json": HandFile,
    "model.schema.json": ModelFile,
    "plan.schema.json": PlanFile,
    "trial.schema.json": TrialResult,
    "measured-state.schema.json": MeasuredState,
    "noise.schema.json": NoiseFile,
    "campaign.schema.json": CampaignSettings,
    "campaign-trial.schema.json": CampaignTrial,
    "robot-trials.schema.json": RobotRecord,
}

__all__ = [
    "FILE_SCHEMAS",
    "CampaignSettings",
    "CampaignTrial",
    "HandFile",
    "MeasuredState",
    "ModelFile",
    "NoiseFile",
    "ObjectFile",
    "PlanFile",
    "PlanStep",
    "RobotRecord",
    "Snapshot",
    "StepCommand",
    "TrialResult",
    "parse",
]
