"""Hand parameters, read from a data file so that another hand is a new file, not new code."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from vftwin.errors import InputError, NotFoundError
from vftwin.storage import read_json

HAND_SCHEMA = "vftwin-hand/1"
HANDS_DIR = Path(__file__).resolve().parents[1] / "data" / "hands"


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

    @property
    def pad_area(self) -> float:
        return self.finger_length * self.pad_height


def hand_from_spec(spec: dict[str, Any], where: str = "hand spec") -> Hand:
    if not isinstance(spec, dict) or spec.get("schema") != HAND_SCHEMA:
        raise InputError(f"expected schema {HAND_SCHEMA!r}", where)
    vals: dict[str, Any] = {"name": str(spec.get("name", "unnamed")), "spec": spec}
    try:
        fr = spec["friction"]
        vals["mu_high"] = float(fr["high"])
        vals["mu_low"] = float(fr["low"])
        for f in fields(Hand):
            if f.name not in vals and f.name != "spec":
                vals[f.name] = float(spec[f.name])
    except KeyError as e:
        raise InputError(f"missing key {e.args[0]!r}", where) from None
    except (TypeError, ValueError) as e:
        raise InputError(f"bad value: {e}", where) from None
    hand = Hand(**vals)
    if not (0 < hand.d_min < hand.d_max) or hand.palm_width <= 0 or hand.pad_height <= 0:
        raise InputError("needs 0 < d_min < d_max, palm_width > 0 and pad_height > 0", where)
    return hand


def load_hand(name_or_path: str = "reference") -> Hand:
    p = Path(name_or_path)
    if not p.suffix:
        p = HANDS_DIR / f"{name_or_path}.json"
    if not p.is_file():
        known = ", ".join(sorted(f.stem for f in HANDS_DIR.glob("*.json")))
        raise NotFoundError(f"no hand {name_or_path!r} (known: {known})")
    return hand_from_spec(read_json(p, "hand file"), str(p))
