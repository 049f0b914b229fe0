"""Study axes over a hand file's numeric values, and the hands they derive from a base hand.

An axis is `PATH=SPEC`: PATH a dotted path into the hand file (palm_width, friction.high,
physics.pivot_max_skew; an actuated palm's palm_actuation.speed, .step, .force and
palm_actuation.range.0 / .1, its range's ends), SPEC either `LO:HI:N` (N factors from LO
to HI times the base value) or a comma list of absolute values in SI units (`1.2,1.6,2.0`).
"""

from __future__ import annotations

import copy
import itertools
import math
import re
from dataclasses import dataclass
from typing import Any

from vftwin.errors import InputError
from vftwin.schemas.hand import HandFile, PadTwin, PhysicsLimits

AXES_MAX_POINTS = 10_000  # hands in one grid: past this, a unit slip more likely than a study
_SUBRECORDS = {"physics": PhysicsLimits, "pads": PadTwin}


@dataclass(frozen=True)
class Axis:
    path: str
    values: tuple[float, ...]  # absolute values (SI)
    factors: tuple[float, ...] | None = None  # relative axes: the factors of the base value

    def label(self, i: int) -> str:
        return f"{self.factors[i]:.3g}x" if self.factors is not None else f"{self.values[i]:g}"


def numeric_paths(base: dict[str, Any]) -> list[str]:
    """The dotted paths of the hand file's numeric values (the base file's, and the physics
    thresholds the schema defaults), sorted."""
    out: list[str] = []
    for key, val in base.items():
        if isinstance(val, bool):
            continue
        if isinstance(val, (int, float)):
            out.append(key)
        elif isinstance(val, dict) and key != "evidence":
            for k, v in val.items():
                if _is_number(v):
                    out.append(f"{key}.{k}")
                elif isinstance(v, list):  # e.g. palm_actuation.range: .0 the min, .1 the max
                    out += [f"{key}.{k}.{i}" for i, x in enumerate(v) if _is_number(x)]
    for key, rec in _SUBRECORDS.items():
        for name, f in rec.model_fields.items():
            if isinstance(f.default, (int, float)) and not isinstance(f.default, bool):
                out.append(f"{key}.{name}")
    return sorted(set(out))


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def base_value(base: dict[str, Any], path: str) -> float:
    head, _, rest = path.partition(".")
    if not rest:
        return float(base[head])
    sub = base.get(head) or {}
    key, _, index = rest.partition(".")
    if index:  # an element of a list value (palm_actuation.range.1)
        return float(sub[key][int(index)])
    if rest in sub:
        return float(sub[rest])
    return float(_SUBRECORDS[head].model_fields[rest].default)


_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE = re.compile(rf"^({_NUM}):({_NUM}):(\d+)$")
_LIST = re.compile(rf"^{_NUM}(?:,{_NUM})*$")


def parse_axis(text: str, base: dict[str, Any]) -> Axis:
    """One `--axis PATH=SPEC`; InputError (one line) naming what is wrong."""
    path, eq, spec = text.partition("=")
    path, spec = path.strip(), spec.replace(" ", "")
    valid = numeric_paths(base)
    if not eq or not path:
        raise InputError(f"--axis {text!r}: expected PATH=LO:HI:N or PATH=V1,V2,...")
    if path not in valid:
        hint = (
            "; palm_actuation values need a base hand with an actuated palm, e.g. --hand "
            "reference_actuated_palm"
            if path.startswith("palm_actuation.") and "palm_actuation" not in base
            else ""
        )
        raise InputError(
            f"--axis {text!r}: unknown hand value {path!r} (valid: {', '.join(valid)}){hint}"
        )
    m = _RANGE.match(spec)
    if m:
        lo, hi, n = float(m[1]), float(m[2]), int(m[3])
        if n < 1 or lo <= 0 or hi <= 0:
            raise InputError(f"--axis {text!r}: LO:HI:N needs factors > 0 and N >= 1")
        factors = tuple(lo if n == 1 else lo + (hi - lo) * i / (n - 1) for i in range(n))
        factors = tuple(round(f, 10) for f in factors)
        ref = base_value(base, path)
        return Axis(path, tuple(float(f"{ref * f:.10g}") for f in factors), factors)
    if _LIST.match(spec):
        values = tuple(float(v) for v in spec.split(","))
        if any(not math.isfinite(v) for v in values):
            raise InputError(f"--axis {text!r}: values must be finite numbers")
        return Axis(path, values)
    raise InputError(
        f"--axis {text!r}: expected LO:HI:N (factors of the base value) or a "
        "comma list of values in SI units"
    )


def parse_axes(texts: list[str], base: dict[str, Any]) -> list[Axis]:
    axes = [parse_axis(t, base) for t in texts]
    paths = [a.path for a in axes]
    dup = sorted({p for p in paths if paths.count(p) > 1})
    if dup:
        raise InputError(f"--axis: {', '.join(dup)} given more than once")
    if math.prod(len(a.values) for a in axes) > AXES_MAX_POINTS:
        raise InputError(f"--axis: the grid has more than {AXES_MAX_POINTS} hands")
    return axes


def set_value(hand: dict[str, Any], path: str, value: float) -> None:
    head, _, rest = path.partition(".")
    key, _, index = rest.partition(".")
    if not rest:
        hand[head] = value
    elif index:  # an element of a list value: the list copied, the element replaced
        items = list(hand[head][key])
        items[int(index)] = value
        hand[head][key] = items
    else:
        hand.setdefault(head, {})[rest] = value


def hand_id(values: dict[str, float]) -> str:
    """A folder and hand name for these values: palm_width-0.03__friction.high-1.6."""
    if not values:
        return "base"
    return "__".join(f"{p}-{v:g}" for p, v in values.items())


def derive_hand(base: dict[str, Any], values: dict[str, float]) -> dict[str, Any]:
    """The base hand file with `values` set, named and described after them."""
    hand = copy.deepcopy(base)
    for p, v in values.items():
        set_value(hand, p, v)
    hid = hand_id(values)
    name = re.sub(r"[^a-z0-9_\-]", "-", f"{base.get('name', 'hand')}-{hid}".lower())[:64]
    hand["name"] = name.strip("-_") or "hand"
    changed = ", ".join(f"{p} = {v:g}" for p, v in values.items())
    hand["description"] = (
        f"{base.get('name', 'the base hand')} with {changed} (vftwin design)"
        if values
        else str(base.get("description", ""))
    )
    return hand


def grid(axes: list[Axis]) -> list[dict[str, float]]:
    """Every combination of the axes' values, in axis order."""
    return [
        dict(zip([a.path for a in axes], combo, strict=True))
        for combo in itertools.product(*(a.values for a in axes))
    ]


def hand_problem(hand: dict[str, Any]) -> str | None:
    """Why the hand file is implausible (its schema's one line), None when it is fine."""
    from vftwin.schemas.validate import parse

    try:
        parse(HandFile, hand, "hand")
    except InputError as e:
        return str(e)
    return None


def normalised_change(base: dict[str, Any], values: dict[str, float]) -> float:
    """Euclidean distance from the base hand in relative units: sqrt(sum (v/v0 - 1)^2)."""
    total = 0.0
    for p, v in values.items():
        ref = base_value(base, p)
        total += ((v - ref) / ref) ** 2 if ref else v**2
    return math.sqrt(total)
