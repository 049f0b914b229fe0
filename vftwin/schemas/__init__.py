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


from typing import Any

from vftwin.lazy_exports import lazy_exports

# name -> the module defining it. Imported on first use (module __getattr__): importing one
# schema module (`vftwin.schemas.hand`) does not load every schema, which `vftwin plan` and
# `vftwin next` would pay at start-up.
_HOMES = {
    "CampaignSettings": "campaign",
    "CampaignTrial": "campaign",
    "HandFile": "hand",
    "MeasuredState": "measured",
    "ModelFile": "model",
    "NoiseFile": "noise",
    "ObjectFile": "object",
    "PlanFile": "plan",
    "PlanStep": "plan",
    "Snapshot": "plan",
    "StepCommand": "plan",
    "RobotRecord": "robot",
    "TrialResult": "trial",
    "parse": "validate",
}

# file name in docs/schemas/ -> model name
_FILE_SCHEMA_NAMES = {
    "object.schema.json": "ObjectFile",
    "hand.schema.json": "HandFile",
    "model.schema.json": "ModelFile",
    "plan.schema.json": "PlanFile",
    "trial.schema.json": "TrialResult",
    "measured-state.schema.json": "MeasuredState",
    "noise.schema.json": "NoiseFile",
    "campaign.schema.json": "CampaignSettings",
    "campaign-trial.schema.json": "CampaignTrial",
    "robot-trials.schema.json": "RobotRecord",
}


_export = lazy_exports(__name__, _HOMES)


def __getattr__(name: str) -> Any:
    if name == "FILE_SCHEMAS":  # file name in docs/schemas/ -> model
        return {f: _export(m) for f, m in _FILE_SCHEMA_NAMES.items()}
    return _export(name)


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
