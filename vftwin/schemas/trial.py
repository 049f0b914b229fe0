"""Trial result (schema vftwin-trial/1): one run of a plan in the twin, everything measured."""


from typing import Literal

from pydantic import Field

from vftwin.schemas.base import Flag, FreeText, JsonMap, Label, Record, Seconds, integer, number
from vftwin.schemas.measured import MeasuredState
from vftwin.schemas.plan import Overlaps, TaskId

RESULT_SCHEMA = "vftwin-trial/1"
Millimetres = number("mm", lo=-1e6, hi=1e6)
Degrees = number("deg", lo=-360.0, hi=360.0)
Ratio = number("", lo=0.0, hi=1.0 + 1e-6)
# an arm driver's name: the shipped ones are "panda", "panda-dynamic" and "floating"; the
# registry (vftwin/twin/arms.py) is open, so a file names any registered arm
Arm = Label


class FingerComparison(Record):
    predicted_face: Label
    measured_face: Label | None
    face_match: Flag
    centroid_error_mm: Millimetres | None = None
    iou: Ratio
    iou_points: Ratio
    d_error_mm: Millimetres | None = None
    z_error_mm: Millimetres | None = None
    overlap: Ratio
    predicted_overlap: Ratio


class FingerComparisons(Record):
    left: FingerComparison
    right: FingerComparison


class Comparison(Record):
    """Predicted snapshot against the measured state."""

    face_match: Flag
    centroid_error_mm: Millimetres | None = None
    rotation_error_deg: Degrees
    iou: Ratio
    fingers: FingerComparisons
    measured: MeasuredState | None = None


class StepResult(Comparison):
    index: integer(lo=0)  # type: ignore[valid-type]
    primitive: Label
    sim_time_s: Seconds


class ArmReach(Record):
    max_error_mm: number("mm", lo=0.0)  # type: ignore[valid-type]
    max_error_deg: number("deg", lo=0.0)  # type: ignore[valid-type]
    in_reach: Flag


class Final(Record):
    overlap: Overlaps
    predicted_overlap: Overlaps | None = None
    measured: MeasuredState | None = None


class TrialResult(Record):
    schema_: Literal["vftwin-trial/1"] = Field(alias="schema")
    task: TaskId | None = None
    object: Label
    arm: Arm
    seed: int
    params: JsonMap = Field(description="every twin parameter of the run")
    dropped: Flag
    drop_step: integer(lo=-1) | None = None  # type: ignore[valid-type]
    drop_reason: FreeText | None = None
    start_grasp: Literal["from_table", "handover"]
    events: list[FreeText]
    arm_reach: ArmReach | None = None
    n_steps: integer(lo=0)  # type: ignore[valid-type]
    executed_steps: integer(lo=0)  # type: ignore[valid-type]
    start: Comparison
    steps: list[StepResult]
    final: Final
    sim_time_s: Seconds
    wall_time_s: Seconds
    loop: Literal["open", "closed"] | None = Field(None, description="closed: the re-planning "
                                                   "controller chose the steps (vftwin/control)")
    control: JsonMap | None = Field(None, description="closed loop: re-plans, steps executed, "
                                    "planning time (s), the controller's decisions")
