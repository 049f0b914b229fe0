"""Hand file (schema vftwin-hand/1): the dimensions and pad frictions of a two-finger hand."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_validator

from vftwin.schemas.base import FreeText, Friction, Name, PositiveMetres, Record, number

HAND_SCHEMA = "vftwin-hand/1"
JointAngle = number("rad", lo=0.0, hi=math.pi)


class PadFriction(Record):
    high: Friction
    low: Friction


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


class PhysicsLimits(Record):
    """Thresholds of the physics model's constraints (docs/model.md, "Named models")."""

    roll_friction_margin: number("", lo=0.0, lo_open=True, hi=100.0) = Field(  # type: ignore[valid-type]
        default=1.0, description="a rotation needs mu_high x object friction >= this x the "
        "slope of the line between the two corners it rolls about")
    roll_end_margin: number("rad", lo=0.0, hi=0.5) = Field(  # type: ignore[valid-type]
        default=0.05, description="a rotation must end at least this far inside the joint "
        "limits (the twin stops short of a limit); unit: rad")
    roll_path_margin: number("rad", lo=0.0, hi=0.5) = Field(  # type: ignore[valid-type]
        default=0.02, description="a rotation's fingers must stay at least this far inside "
        "the joint limits along the whole roll (a finger at its stop cannot follow); unit: rad")
    pivot_engagement: number("m", lo=0.0, hi=1.0) = Field(  # type: ignore[valid-type]
        default=0.015, description="a pivot needs each contact to reach at least this far "
        "in from the fingertip (objects held on the last mm slide out); unit: m")
    pivot_max_skew: number("rad", lo=0.0, hi=1.6) = Field(  # type: ignore[valid-type]
        default=0.15, description="a pivot needs the fingers within this angle of parallel "
        "(two low pads at a larger angle wedge the object out toward the fingertips); unit: rad")
    slide_max_skew: number("rad", lo=0.0, hi=3.2) = Field(  # type: ignore[valid-type]
        default=0.4, description="a slide needs the fingers within this angle of parallel, "
        "before and after it (far from parallel the object slides out); unit: rad")
    move_grip_fraction: number("", lo=0.0, lo_open=True, hi=1.0) = Field(  # type: ignore[valid-type]
        default=0.2, description="in a move the hand squeezes with the force at which the two "
        "low pads' friction carries this share of the object's weight (the twin's move grip)")
    move_tip_margin: number("", lo=0.0, lo_open=True, hi=100.0) = Field(  # type: ignore[valid-type]
        default=1.0, description="a move's wedge (fingers off parallel, both pads low) may "
        "push the object with at most this x gravity's moment about the base edge it would "
        "tip over")
    slide_switch_max: number("rad", lo=0.0, hi=3.2) = Field(  # type: ignore[valid-type]
        default=0.14, description="a slide toward the palm that takes the object over from "
        "the other pad's chain needs the two chains' finger angles within this; unit: rad")
    slide_switch_max_tipward: number("rad", lo=0.0, hi=3.2) = Field(  # type: ignore[valid-type]
        default=0.14, description="the same for a slide toward the fingertip; unit: rad")
    roll_min_engagement: number("", lo=0.0, hi=1.0) = Field(  # type: ignore[valid-type]
        default=0.5, description="a rotation needs more than this share of each pad's "
        "height on the object (along the hand normal)")


class HandFile(Record):
    schema_: Literal["vftwin-hand/1"] = Field(alias="schema")
    name: Name = "unnamed"
    description: FreeText = ""
    palm_width: PositiveMetres = Field(description="between the two finger joint axes; unit: m")
    finger_width: PositiveMetres = Field(description="joint axis line to pad surface; unit: m")
    finger_length: PositiveMetres = Field(description="pad length along the finger; unit: m")
    pad_height: PositiveMetres = Field(description="pad extent along the hand normal; unit: m")
    d_min: PositiveMetres
    d_max: PositiveMetres
    theta_left_max: JointAngle
    theta_right_min: JointAngle
    friction: PadFriction
    move_clearance: PositiveMetres = Field(
        description="pad centre above the table needed to move the contact up/down; unit: m")
    pivot_clearance: PositiveMetres = Field(
        description="pad centre above the table needed to pivot; unit: m")
    pads: PadTwin | None = Field(None, description="the twin's pad model and pad stiffness")
    evidence: dict[str, FreeText] = Field(
        default_factory=dict, description="why each value is what it is, keyed by its field "
        "(friction.high, pads.pad_stiffness, ...); docs/calibration.md has the measurements")


    physics: PhysicsLimits = Field(default_factory=PhysicsLimits,
                                   description="thresholds of the physics model's constraints")

    @model_validator(mode="after")
    def _ranges(self) -> HandFile:
        if not self.d_min < self.d_max:
            raise ValueError(f"d_min must be < d_max (got {self.d_min:g} and {self.d_max:g})")
        if self.d_max > self.finger_length:
            raise ValueError(f"d_max must be <= finger_length (got {self.d_max:g} and "
                             f"{self.finger_length:g})")
        bad = sorted(k for k in self.evidence if not _names_field(k))
        if bad:
            raise ValueError(f"evidence for unknown field(s): {', '.join(bad)}")
        return self


def _names_field(key: str) -> bool:
    """True for a top-level field of the hand file or a dotted one (friction.high)."""
    head, _, rest = key.partition(".")
    fields = HandFile.model_fields
    if head not in fields:
        return False
    if not rest:
        return True
    sub = {"friction": PadFriction, "pads": PadTwin, "physics": PhysicsLimits}.get(head)
    return sub is not None and rest in sub.model_fields
