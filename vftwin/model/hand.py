"""Hand parameters, read from a data file so that another hand is a new file, not new code.

`Hand` is the one hand type of the model, authoring and the twin, read once from the hand file
(or a plan's `hand_spec`) and validated by its schema (vftwin.schemas.hand).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vftwin.errors import NotFoundError
from vftwin.schemas.hand import HAND_SCHEMA, HandFile  # noqa: F401 (HAND_SCHEMA re-exported)
from vftwin.schemas.validate import parse
from vftwin.storage import read_json

HANDS_DIR = Path(__file__).resolve().parents[1] / "data" / "hands"
D_TOL = 1e-9  # m: a d this far outside [d_min, d_max] (rounding) is still inside


@dataclass(frozen=True)
class Hand:
    name: str
    palm_width: float  # m, between the two finger joint axes
    finger_width: float  # m, joint axis line to pad surface
    finger_length: float  # m, pad length along the finger from the joint
    pad_height: float  # m, pad extent along the hand normal
    d_min: float  # m
    d_max: float  # m
    theta_left_max: float  # rad
    theta_right_min: float  # rad
    mu_high: float
    mu_low: float
    move_clearance: float  # m: pad centre above the table needed for move up/down
    pivot_clearance: float  # m: pad centre above the table needed to pivot
    spec: dict[str, Any] = field(hash=False, compare=False, repr=False)
    # the physics model's thresholds (the hand file's "physics" block, docs/model.md)
    roll_friction_margin: float = 1.0
    roll_end_margin: float = 0.05  # rad
    roll_path_margin: float = 0.02  # rad
    pivot_engagement: float = 0.015  # m
    pivot_max_skew: float = 0.15  # rad
    slide_max_skew: float = 0.4  # rad
    move_grip_fraction: float = 0.2  # of the weight the two low pads' friction carries
    move_tip_margin: float = 1.0
    slide_switch_max: float = 0.14  # rad
    slide_switch_max_tipward: float = 0.14  # rad: for a slide toward the fingertip
    roll_min_engagement: float = 0.5  # of the pad height

    @property
    def pad_area(self) -> float:
        return self.finger_length * self.pad_height

    @property
    def d_bounds(self) -> tuple[float, float]:
        """[d_min, d_max] widened by the rounding tolerance: the one d-range check."""
        return self.d_min - D_TOL, self.d_max + D_TOL

    def d_in_range(self, d: float) -> bool:
        lo, hi = self.d_bounds
        return lo <= d <= hi

    @classmethod
    def from_spec(cls, spec: Any, where: str = "hand spec") -> Hand:
        return hand_from_spec(spec, where)


def hand_from_spec(spec: Any, where: str = "hand spec") -> Hand:
    """Validate a hand file's document and build the hand."""
    return hand_from_record(parse(HandFile, spec, where), spec)


def hand_from_record(rec: HandFile, spec: dict[str, Any] | None = None) -> Hand:
    """The hand of a validated hand record (`spec`: its document, kept as `Hand.spec`;
    None: the record's own JSON)."""
    spec = rec.to_json() if spec is None else spec
    return Hand(
        name=rec.name,
        palm_width=rec.palm_width,
        finger_width=rec.finger_width,
        finger_length=rec.finger_length,
        pad_height=rec.pad_height,
        d_min=rec.d_min,
        d_max=rec.d_max,
        theta_left_max=rec.theta_left_max,
        theta_right_min=rec.theta_right_min,
        mu_high=rec.friction.high,
        mu_low=rec.friction.low,
        move_clearance=rec.move_clearance,
        pivot_clearance=rec.pivot_clearance,
        spec=spec,
        roll_friction_margin=rec.physics.roll_friction_margin,
        roll_end_margin=rec.physics.roll_end_margin,
        roll_path_margin=rec.physics.roll_path_margin,
        pivot_engagement=rec.physics.pivot_engagement,
        pivot_max_skew=rec.physics.pivot_max_skew,
        slide_max_skew=rec.physics.slide_max_skew,
        move_grip_fraction=rec.physics.move_grip_fraction,
        move_tip_margin=rec.physics.move_tip_margin,
        slide_switch_max=rec.physics.slide_switch_max,
        slide_switch_max_tipward=rec.physics.slide_switch_max_tipward,
        roll_min_engagement=rec.physics.roll_min_engagement,
    )


def load_hand(name_or_path: str = "reference") -> Hand:
    p = Path(name_or_path)
    if not p.suffix and len(p.parts) == 1:  # a name: confined to the hands folder
        p = HANDS_DIR / f"{name_or_path}.json"
    if not p.is_file():
        known = ", ".join(sorted(f.stem for f in HANDS_DIR.glob("*.json")))
        raise NotFoundError(f"no hand {name_or_path!r} (known: {known})")
    return hand_from_spec(read_json(p, "hand file"), str(p))
