"""Hand parameters, read from a data file so that another hand is a new file, not new code.

`Hand` is the one hand type of the model, authoring and the twin, read once from the hand file
(or a plan's `hand_spec`) and validated by its schema (vftwin.schemas.hand).
"""

from __future__ import annotations

import dataclasses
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
class PalmDrive:
    """The hand file's `palm_actuation` block: the palm width's range, speed, force and the
    width change of one palm primitive (vftwin.schemas.hand.PalmActuation)."""

    lo: float  # m
    hi: float  # m
    speed: float  # m/s
    force: float  # N
    step: float  # m

    def in_range(self, w: float) -> bool:
        return self.lo - D_TOL <= w <= self.hi + D_TOL


@dataclass(frozen=True)
class Hand:
    """The hand file's values, field for field under the file's names (the geometry, the
    pads' friction as `mu_high`/`mu_low`, the `physics` block's thresholds flattened): built
    by `hand_from_spec` from the schema's record, so the schema is the one home of every
    value and its default."""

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
    roll_friction_margin: float
    roll_end_margin: float  # rad
    roll_path_margin: float  # rad
    pivot_engagement: float  # m
    pivot_max_skew: float  # rad
    slide_max_skew: float  # rad
    move_grip_fraction: float  # of the weight the two low pads' friction carries
    pivot_tip_margin: float  # the pivot's low-pad drag over gravity's hold against toppling
    move_tip_margin: float
    slide_switch_max: float  # rad
    slide_switch_max_tipward: float  # rad: for a slide toward the fingertip
    slide_switch_max_opening: float  # rad: the same, the fingers opening toward their tips
    slide_switch_min_reach: float  # m: a switching slide's high pad, in from the fingertip
    slide_bearing_skew: float  # rad: from it on, the low pad bears on its face's nearest edge
    slide_min_bearing: float  # m: that edge's length within the pad's height, at least
    slide_grip_force: float  # N: the squeeze of a slide (the twin's grip_force)
    slide_spin_margin: float  # of the high pad's torsional friction
    roll_min_engagement: float  # of the pad height
    # the twin's pad model and stiffness (the "pads" block; None: the twin's default)
    pad_model: str | None = None
    pad_stiffness: float | None = None  # N/m
    # the palm's width drive (the "palm_actuation" block); None: a fixed palm
    palm_actuation: PalmDrive | None = None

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

    @property
    def actuated(self) -> bool:
        return self.palm_actuation is not None

    def with_palm(self, width: float) -> Hand:
        """This hand with its palm at `width` (m): an actuated palm's current width."""
        return self if width == self.palm_width else dataclasses.replace(self, palm_width=width)

    @classmethod
    def from_spec(cls, spec: Any, where: str = "hand spec") -> Hand:
        return hand_from_spec(spec, where)

    @classmethod
    def from_record(cls, rec: HandFile, spec: Any) -> Hand:
        """The hand of a parsed hand file: every top-level value under its own name, the
        friction, the pads and physics blocks flattened (no field copied by hand)."""
        own = {f.name for f in dataclasses.fields(cls)}
        vals: dict[str, Any] = {k: getattr(rec, k) for k in HandFile.model_fields
                                if k in own and k not in ("spec", "palm_actuation")}
        vals.update(rec.physics.model_dump())
        if rec.pads is not None:
            vals.update(rec.pads.model_dump())
        pa = rec.palm_actuation
        drive = None if pa is None else PalmDrive(pa.range[0], pa.range[1], pa.speed, pa.force,
                                                  pa.step)
        return cls(mu_high=rec.friction.high, mu_low=rec.friction.low, spec=spec,
                   palm_actuation=drive, **vals)


def hand_from_spec(spec: Any, where: str = "hand spec") -> Hand:
    """Validate a hand file's document and build the hand."""
    return Hand.from_record(parse(HandFile, spec, where), spec)


def hand_from_record(rec: HandFile, spec: dict[str, Any] | None = None) -> Hand:
    """The hand of a validated hand record (`spec`: its document, kept as `Hand.spec`;
    None: the record's own JSON)."""
    return Hand.from_record(rec, rec.to_json() if spec is None else spec)


def load_hand(name_or_path: str = "reference") -> Hand:
    p = Path(name_or_path)
    if not p.suffix and len(p.parts) == 1:  # a name: confined to the hands folder
        p = HANDS_DIR / f"{name_or_path}.json"
    if not p.is_file():
        known = ", ".join(sorted(f.stem for f in HANDS_DIR.glob("*.json")))
        raise NotFoundError(f"no hand {name_or_path!r} (known: {known})")
    return hand_from_spec(read_json(p, "hand file"), str(p))
