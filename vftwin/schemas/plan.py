"""Plan file (schema vftwin-plan/1): what the planner writes, the twin executes and a robot reads.

`PlanStep` is a step: its `StepCommand` fields (pads, control, finger angles, arm motion,
rotation, slide, and the open `params` of third-party primitives) and the predicted
`Snapshot` after it. `primitive` and `family` are names, not an enumeration: plugins add
primitives of their own families.
"""


import math
from typing import Annotated, Any, Literal

from pydantic import Field, SerializerFunctionWrapHandler, model_serializer

from vftwin.schemas.base import (
    Control,
    Flag,
    Fraction,
    FreeText,
    HalfTurn,
    JsonMap,
    Label,
    Metres,
    Name,
    NonNegMetres,
    Pad,
    Point2,
    Point3,
    PositiveMetres,
    Record,
    Side,
    Vector3,
    integer,
    number,
)
from vftwin.schemas.hand import HandFile
from vftwin.schemas.object import ObjectFile

PLAN_SCHEMA = "vftwin-plan/1"
FingerAngle = number("rad", lo=-math.pi, hi=math.pi, doc="finger joint angle")
Degrees = number("deg", lo=-360.0, hi=360.0)
Cost = number("", lo=0.0, hi=1e12)
TaskId = Annotated[str, Field(pattern=r"^[a-z0-9][a-z0-9_\-]*/[A-Za-z0-9][A-Za-z0-9_\-]*$",
                              max_length=129, description="OBJECT/TASK")]


class PerSide(Record):
    """A value for each finger."""

    def side(self, side: str) -> Any:
        return getattr(self, side)

    def by_side(self) -> dict[str, Any]:
        """{"left": ..., "right": ...}"""
        return {"left": self.left, "right": self.right}


class Pads(PerSide):
    left: Pad
    right: Pad


class Controls(PerSide):
    left: Control
    right: Control


class FingerAngles(PerSide):
    left: FingerAngle
    right: FingerAngle


class Overlaps(PerSide):
    left: Fraction
    right: Fraction


class NoArm(Record):
    motion: Literal["none"]


class Translate(Record):
    motion: Literal["translate"]
    direction: Literal["hand_normal"] = "hand_normal"
    distance: Annotated[Metres, Field(description="signed along the hand normal; unit: m")]
    table_contact: Flag | None = None
    mechanism: FreeText | None = None


class PivotStage(Record):
    name: Label
    pads: Pads


class Pivot(Record):
    motion: Literal["pivot"]
    axis: Literal["contact_normal"] = "contact_normal"
    angle: HalfTurn
    angle_deg: Degrees | None = None
    pivot_point: Point3 | None = None
    direction: FreeText | None = None
    stages: list[PivotStage] | None = None


class CustomArm(Record):
    """A third-party primitive's own arm motion: its twin executor reads the step's `params`."""

    motion: Literal["custom"]
    table_contact: Flag | None = None
    description: FreeText | None = None


ArmMotion = Annotated[NoArm | Translate | Pivot | CustomArm, Field(discriminator="motion")]


class Rotation(Record):
    axis: Literal["hand_normal"] = "hand_normal"
    angle: HalfTurn
    angle_deg: Degrees | None = None


class Slide(Record):
    finger: Side
    distance: Metres


class Snap(Record):
    """How far the lattice snap moved each value (issue 14), metres, 0.0 when nothing."""

    d_left: Metres
    d_right: Metres
    z: Metres


class SnapState(Record):
    left_face: Label
    right_face: Label
    distal: Vector3
    hand_normal: Vector3 | None = None
    width: PositiveMetres | None = None
    d_left: Metres
    d_right: Metres
    z: Metres


class ContactRegion(Record):
    face: Label
    polygon: Annotated[list[Point2], Field(description="face frame, m (empty: no contact)")]
    area: Annotated[NonNegMetres, Field(description="m^2")]


class Contacts(PerSide):
    left: ContactRegion
    right: ContactRegion


class Snapshot(Record):
    """The predicted grasp state."""

    state: SnapState
    finger_angles: FingerAngles | None = None
    flat_on: Side | None = Field(
        None, description="the pad the finger angles hold the object flat on (the closed "
        "chain fixed to it), as the planner solved them; absent in plans made before it was "
        "recorded (the twin then solves the chains again)")
    contact: Contacts
    overlap: Overlaps | None = None


class StepCommand(Record):
    """What a step commands the hand and the arm to do."""

    pads: Pads
    control: Controls
    finger_angles: Annotated[FingerAngles, Field(description="joint targets at the end, rad")]
    arm: ArmMotion = Field(default_factory=lambda: NoArm(motion="none"))
    rotation: Rotation | None = None
    slide: Slide | None = None
    params: JsonMap | None = Field(
        None, description="primitive-specific data of third-party primitives (open mapping)")


STEP_HEAD = ("index", "primitive", "family", "cost")


class PlanStep(StepCommand):
    index: integer(lo=0)  # type: ignore[valid-type]
    primitive: Label
    family: Label | None = None
    cost: Cost | None = None
    snap: Snap | None = None
    after: Snapshot
    predicted_success: Fraction | None = Field(
        None, description="the success model's p that the twin executes this step (vftwin/risk)")

    def command(self) -> StepCommand:
        return StepCommand.model_validate(self.model_dump(include=set(StepCommand.model_fields)))

    @model_serializer(mode="wrap")
    def _file_order(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        """The plan file's key order: what the step is (index, primitive, family, cost),
        then its command, then what it predicts."""
        out = handler(self)
        head = {k: out.pop(k) for k in STEP_HEAD if k in out}
        return {**head, **out}


class Totals(Record):
    cost: Cost | None = None
    steps: integer(lo=0) | None = None  # type: ignore[valid-type]
    overlap: Overlaps | None = None
    goal_reached: Flag | None = None
    predicted_success: Fraction | None = Field(
        None, description="the product of the steps' predicted success")
    risk: number("", lo=0.0, hi=1e9) | None = Field(  # type: ignore[valid-type]
        None, description="lambda of the risk cost lambda * -log p per step the plan was made with")
    risk_cost: Cost | None = Field(None, description="the plan's risk terms summed (cost: the "
                                   "primitives' costs only)")


class PlanFile(Record):
    schema_: Literal["vftwin-plan/1"] = Field(alias="schema")
    object: Name
    task: TaskId | None = None
    hand: Name | None = None
    model: Name | None = Field(default=None, description="the planner model the plan was "
                               "made with (vftwin/data/models/NAME.json)")
    strategy: Label | None = None
    heuristic: Label | None = None
    weight: number("", lo=0.0, hi=1e9) | None = None  # type: ignore[valid-type]
    resolution: PositiveMetres | None = None
    status: Literal["solved", "partial", "infeasible"] = "solved"
    message: FreeText | None = None
    constraints: list[Label] | None = None
    goals: Annotated[list[Label], Field(min_length=1)]
    object_spec: ObjectFile
    hand_spec: HandFile
    start: Snapshot
    steps: list[PlanStep]
    totals: Totals | None = None
    stats: JsonMap = Field(default_factory=dict,
                                  description="search statistics (open mapping)")
