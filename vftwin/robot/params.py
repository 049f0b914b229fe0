"""The noise profile's parameters a calibration fits, what each fitted number means, its range.

A calibration parameter is one of the profile's physical parameters (the one declaration,
NOISE_PARAMETERS, vftwin/schemas/noise_parameters.py). Its fitted number theta is either

* a **spread** (finger_noise, arm_noise, grasp_offset): the standard deviation of that
  perturbation (finger_noise: rad on every finger position target, the servo's position error;
  arm_noise: m on every arm waypoint; grasp_offset: m per axis of the start grasp, a normal
  clipped at 3 theta), or
* a **value** (pad_switch_delay, pad_switch_residual, finger_backlash, grip_droop,
  pad_spin_friction: the failure mechanisms of twin/mechanisms.py): the parameter's
  constant value in every trial, or
* a **factor** (pad_mu_high, pad_mu_low, object_mu, mass_scale, size_scale) applied to the
  base profile's distribution of it: its location (mean, low and high, or value) times theta,
  the shape kept (pad_mu_low 0.8: the low-friction surface grips 0.8x what the base profile
  draws).

No parameter is a drop probability, none is per object or per task: drops come from the
twin's physics under the drawn values.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from vftwin.errors import InputError
from vftwin.schemas.noise_parameters import NOISE_PARAMETERS


@dataclass(frozen=True)
class CalParam:
    name: str
    kind: str  # "spread" | "value" | "factor"
    low: float
    high: float
    unit: str
    meaning: str


# the search space: the one declaration's fit, range and meaning of each noise parameter
CAL_PARAMS: dict[str, CalParam] = {
    p.name: CalParam(p.name, p.fit, *p.fit_range, p.fit_unit, p.fit_doc)
    for p in sorted(NOISE_PARAMETERS, key=lambda p: p.fit != "spread")}


def check_params(names: list[str]) -> list[str]:
    if not names:
        raise InputError("--params: name at least one parameter (known: "
                         f"{', '.join(CAL_PARAMS)})")
    bad = [n for n in names if n not in CAL_PARAMS]
    if bad:
        raise InputError(f"--params: unknown parameter {bad[0]!r} (known: "
                         f"{', '.join(CAL_PARAMS)})")
    if len(set(names)) != len(names):
        raise InputError("--params: a parameter is named twice")
    return names


def base_value(name: str, base: dict[str, dict[str, Any]]) -> float:
    """theta that leaves the base profile as it is (1 for a factor; the base's spread)."""
    p = CAL_PARAMS[name]
    if p.kind == "factor":
        return 1.0
    spec = base.get(name)
    if p.kind == "value" and spec is not None and spec["dist"] != "const":
        raise InputError(f"--params {name}: the base profile draws it ({spec['dist']}); a "
                         "fitted value replaces a constant only")
    if spec is None:
        return 0.0
    if spec["dist"] == "const":
        v = spec["value"]
    elif spec["dist"] == "normal":
        v = spec["std"]
    else:  # uniform: the std of the draw
        lo, hi = spec["low"], spec["high"]
        v = [(h - lo_) / 12**0.5 for lo_, h in zip(_vec(lo), _vec(hi), strict=True)]
    return float(max(_vec(v)))


def _vec(v: Any) -> list[float]:
    return [float(x) for x in v] if isinstance(v, list) else [float(v)]


def _scale(v: Any, f: float) -> Any:
    return [x * f for x in v] if isinstance(v, list) else v * f


def apply(base: dict[str, dict[str, Any]], values: dict[str, float]) -> dict[str, dict[str, Any]]:
    """The base profile's `params` with the fitted values put in (a new dict)."""
    out = {k: dict(v) for k, v in base.items()}
    for name, theta in values.items():
        p = CAL_PARAMS[name]
        if p.kind in ("spread", "value"):
            if name == "grasp_offset":
                out[name] = {"dist": "normal", "mean": 0.0, "std": theta,
                             "clip": [-3 * theta, 3 * theta]}
            else:
                out[name] = {"dist": "const", "value": theta}
            continue
        spec = dict(out.get(name) or {"dist": "const", "value": 1.0, "relative": True})
        if spec["dist"] == "const":
            spec["value"] = _scale(spec["value"], theta)
        elif spec["dist"] == "uniform":
            spec["low"], spec["high"] = _scale(spec["low"], theta), _scale(spec["high"], theta)
        else:
            spec["mean"] = _scale(spec["mean"], theta)
        if "clip" in spec:
            spec["clip"] = [spec["clip"][0] * theta, spec["clip"][1] * theta]
        out[name] = spec
    return out
