"""Campaign folder records: `campaign.json` (vftwin-campaign/1) and the lines of `trials.jsonl`
(vftwin-campaign-trial/1)."""


from typing import Literal

from pydantic import Field

from vftwin.schemas.base import Flag, FreeText, JsonMap, Record, Seconds, integer
from vftwin.schemas.noise import NoiseFile
from vftwin.schemas.plan import Overlaps, TaskId
from vftwin.schemas.trial import Arm

CAMPAIGN_SCHEMA = "vftwin-campaign/1"
TRIAL_SCHEMA = "vftwin-campaign-trial/1"


class CampaignSettings(Record):
    schema_: Literal["vftwin-campaign/1"] = Field(alias="schema")
    tasks: list[TaskId]
    trials: integer(lo=1)  # type: ignore[valid-type]
    seed: integer(lo=0)  # type: ignore[valid-type]
    noise: NoiseFile
    arm: Arm
    planner: JsonMap = Field(description="planner options (search, heuristic, ...)")
    catalog_dirs: list[str] | None = None
    created: FreeText | None = Field(None, description="ISO 8601 time, UTC")
    code: JsonMap | None = Field(None, description="versions of the code that ran it")
    loop: Literal["open", "closed"] | None = Field(None, description="closed: trials re-plan "
                                                   "from the measured state (default open)")


class CampaignTrial(Record):
    """One finished trial; an error record (status "error") has no outcome fields."""

    schema_: Literal["vftwin-campaign-trial/1"] = Field(alias="schema")
    task: TaskId
    object: str | None = None
    trial: integer(lo=0)  # type: ignore[valid-type]
    seed: integer(lo=0) | None = None  # type: ignore[valid-type]
    noise: FreeText | None = None
    nominal: Flag | None = None
    params: JsonMap | None = Field(None, description="every sampled parameter")
    status: Literal["ok", "error"]
    dropped: Flag | None = None
    overlap: Overlaps | None = None
    drop_step: int | None = None
    drop_reason: FreeText | None = None
    executed_steps: int | None = None
    steps: list[JsonMap] = Field(default_factory=list,
                                        description="per-step errors (StepResult less measured)")
    twin_params: JsonMap | None = None
    sim_time_s: Seconds | None = None
    wall_time_s: Seconds | None = None
    error: FreeText | None = None
    loop: Literal["open", "closed"] | None = None
    control: JsonMap | None = Field(None, description="closed loop: replans, executed_steps, "
                                    "planning_time_s, planning_nodes (search expansions), "
                                    "cost_executed, stop_reason")
