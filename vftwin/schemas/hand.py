"""Hand file (schema vftwin-hand/1): the dimensions and pad frictions of a two-finger hand.

Besides types, the schema holds a hand to what is physically plausible, for a hand file and
for a plan's `hand_spec` alike (both are this record): pad frictions in (0, PAD_MU_MAX] with the
high state above the low one, every length in (0, HAND_LENGTH_MAX], and joint limits that
leave each finger a range of motion and the two fingers a common angle (so they can be
parallel). A value outside is one error line naming the file and the field.
"""


import math
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationInfo, field_validator, model_validator
from pydantic_core import PydanticCustomError

from vftwin.schemas.base import FreeText, Name, Record, number

HAND_SCHEMA = "vftwin-hand/1"
# Generous bounds around the shipped hands (vftwin/data/hands: friction 1.0-1.6 high, 0.05
# low; palm 60 mm, fingers 130 mm, pads 30 mm): rubber on plastic stays below ~2, and a hand
# longer than half a metre is a unit mistake (millimetres written as metres) more likely than
# a hand.
PAD_MU_MAX = 3.0
HAND_LENGTH_MAX = 0.5  # m
# The joint stops the twin gives each finger on its other side (vftwin/twin/description.py):
# the left finger turns in [JOINT_STOP, theta_left_max], the right in
# [theta_right_min, pi - JOINT_STOP].
JOINT_STOP = 0.2  # rad
PadMu = number(lo=0.0, lo_open=True, hi=PAD_MU_MAX, noun="a friction coefficient")
HandLength = number("m", lo=0.0, lo_open=True, hi=HAND_LENGTH_MAX)
LeftJointMax = number("rad", lo=JOINT_STOP, lo_open=True, hi=math.pi,
                      doc="upper joint limit of the left finger (its lower one is 0.2 rad)")
RightJointMin = number("rad", lo=0.0, hi=math.pi - JOINT_STOP,
                       doc="lower joint limit of the right finger (its upper one is pi - 0.2 rad)")


def _implausible(what: str, got: Any) -> PydanticCustomError:
    return PydanticCustomError("vftwin", "expected {e}, got {g}", {"e": what, "g": got})


class PadFriction(Record):
    high: PadMu  # type: ignore[valid-type]
    low: PadMu  # type: ignore[valid-type]

    @field_validator("low")
    @classmethod
    def _below_high(cls, v: float, info: ValidationInfo) -> float:
        high = info.data.get("high")
        if high is not None and not v < high:
            raise _implausible(f"a low friction below the high one ({high:g})", f"{v:g}")
        return v


PadModel = Literal["dual-surface", "friction"]
Stiffness = number("N/m", lo=0.0, hi=1e9)


class PadTwin(Record):
    """How the twin models the pads (vftwin.twin.params.TwinParams; a `--params` override or
    a noise profile still wins)."""
    pad_model: PadModel | None = Field(
        None, description="dual-surface (high pad and low insert switched by collision "
        "filters) or friction (one surface whose coefficient changes at run time)")
    pad_stiffness: Stiffness | None = Field(
        None, description="pad contact stiffness (0: rigid); unit: N/m")


def threshold(default: float, unit: str, hi: float, description: str, *,
              positive: bool = False) -> Any:
    """A field of PhysicsLimits: a finite number of `unit` in [0, hi] ((0, hi] if
    `positive`), its default, and its description (which ends with its unit, if it has one)."""
    text = f"{description}; unit: {unit}" if unit else description
    return Annotated[number(unit, lo=0.0, lo_open=positive, hi=hi),
                     Field(default=default, description=text)]


class PhysicsLimits(Record):
    """Thresholds of the physics model's constraints (docs/model.md, "Named models")."""

    roll_friction_margin: threshold(1.0, "", 100.0, "a rotation needs mu_high x object "
                                    "friction >= this x the slope of the line between the "
                                    "two corners it rolls about", positive=True)
    roll_end_margin: threshold(0.05, "rad", 0.5, "a rotation must end at least this far "
                               "inside the joint limits (the twin stops short of a limit)")
    roll_path_margin: threshold(0.02, "rad", 0.5, "a rotation's fingers must stay at least "
                                "this far inside the joint limits along the whole roll (a "
                                "finger at its stop cannot follow)")
    pivot_engagement: threshold(0.015, "m", 1.0, "a pivot needs each contact to reach at "
                                "least this far in from the fingertip (objects held on the "
                                "last mm slide out)")
    pivot_max_skew: threshold(0.15, "rad", 1.6, "a pivot needs the fingers within this angle "
                              "of parallel (two low pads at a larger angle wedge the object "
                              "out toward the fingertips)")
    slide_max_skew: threshold(0.4, "rad", 3.2, "a slide needs the fingers within this angle "
                              "of parallel, before and after it (far from parallel the object "
                              "slides out)")
    move_grip_fraction: threshold(0.2, "", 1.0, "in a move the hand squeezes with the force "
                                  "at which the two low pads' friction carries this share of "
                                  "the object's weight (the twin's move grip)", positive=True)
    pivot_tip_margin: threshold(1.35, "", 100.0, "in a pivot's low stage the pads' drag at "
                                "the contact's height may be at most this x gravity's moment "
                                "about the object's nearest base edge (a tall object on a "
                                "small base topples)", positive=True)
    move_tip_margin: threshold(1.0, "", 100.0, "a move's wedge (fingers off parallel, both "
                               "pads low) may push the object with at most this x gravity's "
                               "moment about the base edge it would tip over", positive=True)
    slide_switch_max: threshold(0.14, "rad", 3.2, "a slide toward the palm that takes the "
                                "object over from the other pad's chain needs the two chains' "
                                "finger angles within this")
    slide_switch_max_tipward: threshold(0.14, "rad", 3.2, "the same for a slide toward the "
                                        "fingertip")
    slide_switch_max_opening: threshold(0.035, "rad", 3.2, "the same for a slide toward the "
                                        "fingertip while the fingers open toward their tips "
                                        "(the high pad then bears on the face's proximal "
                                        "corner only, and nothing turns the object onto it)")
    slide_switch_min_reach: threshold(0.015, "m", 1.0, "a slide that takes the object over "
                                      "from the other pad's chain needs the high pad's "
                                      "contact to reach at least this far in from the "
                                      "fingertip, before and after it")
    slide_bearing_skew: threshold(0.1, "rad", 3.2, "fingers at least this far from parallel "
                                  "in a slide no longer lie flat on the object: the low pad "
                                  "bears on its face's nearest edge only")
    slide_min_bearing: threshold(0.0075, "m", 1.0, "that edge (within the pad's height) must "
                                 "be at least this long: a vertex or a short edge does not "
                                 "carry the slide")
    slide_grip_force: threshold(3.0, "N", 100.0, "the squeeze a slide holds the object "
                                "with (the twin's grip_force)", positive=True)
    slide_spin_margin: threshold(0.7, "", 100.0, "in a slide the high pad alone holds the "
                                 "object against gravity's turn about the pad's normal: its "
                                 "moment may be at most this x the pad's torsional friction",
                                 positive=True)
    roll_min_engagement: threshold(0.5, "", 1.0, "a rotation needs more than this share of "
                                   "each pad's height on the object (along the hand normal)")


PalmSpeed = number("m/s", lo=0.0, lo_open=True, hi=1.0)
PalmForce = number("N", lo=0.0, lo_open=True, hi=1e4)


class PalmActuation(Record):
    """A palm whose width changes during the manipulation (issue 33): the right finger's
    base on a prismatic joint along the palm, driven in position control. Without this block
    the palm is fixed at `palm_width`."""

    range: tuple[HandLength, HandLength] = Field(  # type: ignore[valid-type]
        description="[min, max] palm width the joint reaches; unit: m")
    speed: PalmSpeed = Field(description="the joint's speed limit; unit: m/s")  # type: ignore[valid-type]
    force: PalmForce = Field(description="the joint's force limit; unit: N")  # type: ignore[valid-type]
    step: HandLength = Field(  # type: ignore[valid-type]
        description="the width change of one palm primitive (palm_widen, palm_narrow); "
        "unit: m")

    @model_validator(mode="after")
    def _range(self) -> "PalmActuation":
        lo, hi = self.range
        if not lo < hi:
            raise _implausible("a palm range [min, max] with min below max", f"[{lo:g}, {hi:g}]")
        if self.step > hi - lo:
            raise _implausible(f"a step of at most the range ({hi - lo:g} m)", f"{self.step:g}")
        return self


class HandFile(Record):
    schema_: Literal["vftwin-hand/1"] = Field(alias="schema")
    name: Name = "unnamed"
    description: FreeText = ""
    palm_width: HandLength = Field(description="between the two finger joint axes; unit: m")  # type: ignore[valid-type]
    finger_width: HandLength = Field(description="joint axis line to pad surface; unit: m")  # type: ignore[valid-type]
    finger_length: HandLength = Field(description="pad length along the finger; unit: m")  # type: ignore[valid-type]
    pad_height: HandLength = Field(description="pad extent along the hand normal; unit: m")  # type: ignore[valid-type]
    d_min: HandLength  # type: ignore[valid-type]
    d_max: HandLength  # type: ignore[valid-type]
    theta_left_max: LeftJointMax  # type: ignore[valid-type]
    theta_right_min: RightJointMin  # type: ignore[valid-type]
    friction: PadFriction
    move_clearance: HandLength = Field(  # type: ignore[valid-type]
        description="pad centre above the table needed to move the contact up/down; unit: m")
    pivot_clearance: HandLength = Field(  # type: ignore[valid-type]
        description="pad centre above the table needed to pivot; unit: m")
    pads: PadTwin | None = Field(None, description="the twin's pad model and pad stiffness")
    palm_actuation: PalmActuation | None = Field(
        None, description="the palm's width drive (range, speed, force, step); absent: a "
        "fixed palm")
    evidence: dict[str, FreeText] = Field(
        default_factory=dict, description="why each value is what it is, keyed by its field "
        "(friction.high, pads.pad_stiffness, ...); docs/calibration.md has the measurements")


    physics: PhysicsLimits = Field(default_factory=PhysicsLimits,
                                   description="thresholds of the physics model's constraints")

    @field_validator("d_max")
    @classmethod
    def _d_range(cls, v: float, info: ValidationInfo) -> float:
        d_min, length = info.data.get("d_min"), info.data.get("finger_length")
        if d_min is not None and not d_min < v:
            raise _implausible(f"a d_max above d_min ({d_min:g} m)", f"{v:g}")
        if length is not None and v > length:
            raise _implausible(f"a d_max of at most finger_length ({length:g} m)", f"{v:g}")
        return v

    @field_validator("theta_right_min")
    @classmethod
    def _fingers_can_be_parallel(cls, v: float, info: ValidationInfo) -> float:
        left = info.data.get("theta_left_max")
        if left is not None and not v < left:
            raise _implausible(
                f"theta_right_min below theta_left_max ({left:g} rad): inverted joint limits "
                "leave the two fingers no common angle", f"{v:g}")
        return v

    @model_validator(mode="after")
    def _ranges(self) -> "HandFile":
        bad = sorted(k for k in self.evidence if not _names_field(k))
        if bad:
            raise ValueError(f"evidence for unknown field(s): {', '.join(bad)}")
        pa = self.palm_actuation
        if pa is not None and not pa.range[0] - 1e-9 <= self.palm_width <= pa.range[1] + 1e-9:
            raise ValueError(f"palm_width {self.palm_width:g} m is outside palm_actuation.range "
                             f"[{pa.range[0]:g}, {pa.range[1]:g}] m")
        return self


def _names_field(key: str) -> bool:
    """True for a top-level field of the hand file or a dotted one (friction.high)."""
    head, _, rest = key.partition(".")
    fields = HandFile.model_fields
    if head not in fields:
        return False
    if not rest:
        return True
    sub = {"friction": PadFriction, "pads": PadTwin, "physics": PhysicsLimits,
           "palm_actuation": PalmActuation}.get(head)
    return sub is not None and rest in sub.model_fields
