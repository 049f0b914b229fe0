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

A parameter whose physical range is documented (NoiseParameter.physical: pad friction from the
literature on its materials) carries a prior (`log_prior`): the study maximises the
log-likelihood plus it, so a region of the search space where the twin needs, say, a PTFE pad
of 0.028 is worth less than an equally likely one inside 0.04-0.2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from vftwin.errors import InputError
from vftwin.schemas.noise_parameters import NOISE_BY_NAME, NOISE_PARAMETERS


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


# the prior's fall-off outside a documented physical range: one standard deviation of the
# log value per quarter beyond its edge ("commonly 0.04-0.2": a value 25 % under 0.04 is as
# far from the literature as one standard deviation)
PRIOR_TAIL = math.log(1.25)
# where a relative draw's file value lives in a plan (plan's copies of the hand's file)
FILE_VALUE: dict[str, tuple[str, ...]] = {
    "pad_mu_high": ("hand_spec", "friction", "high"),
    "pad_mu_low": ("hand_spec", "friction", "low"),
}


def physical_value(name: str, spec: dict[str, Any] | None, nominal: float | None) -> float:
    """The value the twin uses on average under a profile's draw `spec` of `name`: the draw's
    mean (times the file's value `nominal` for a relative draw)."""
    if spec is None:
        m = 1.0 if CAL_PARAMS[name].kind == "factor" else 0.0
        relative = CAL_PARAMS[name].kind == "factor"
    else:
        d = spec["dist"]
        v = (spec["value"] if d == "const" else spec["mean"] if d == "normal"
             else [(lo + hi) / 2 for lo, hi in zip(_vec(spec["low"]), _vec(spec["high"]),
                                                   strict=True)])
        m = float(np.mean(_vec(v)))
        relative = bool(spec.get("relative"))
    if relative:
        if nominal is None:
            raise InputError(f"the prior of {name} needs the file's value its draw multiplies")
        m *= nominal
    return m


def file_values(plans: dict[str, dict[str, Any]]) -> dict[str, float]:
    """The files' values the relative draws multiply, read from the plans' copies of the hand
    (one hand: the median over the plans)."""
    out: dict[str, float] = {}
    for name, path in FILE_VALUE.items():
        vals = []
        for plan in plans.values():
            v: Any = plan
            for k in path:
                v = v.get(k) if isinstance(v, dict) else None
            if isinstance(v, int | float):
                vals.append(float(v))
        if vals:
            out[name] = float(np.median(vals))
    return out


def log_prior(base: dict[str, dict[str, Any]], values: dict[str, float],
              nominal: dict[str, float]) -> dict[str, float]:
    """Per fitted parameter with a documented physical range (NoiseParameter.physical): the
    log prior of the value the twin then uses on average (physical_value): 0 inside the
    range, -(d / PRIOR_TAIL)^2 / 2 outside, d the log distance to the nearer edge. A prior
    from the literature, the same in every study and every refit (not from the robot data)."""
    profile = apply(base, values)
    out: dict[str, float] = {}
    for name in values:
        rng = NOISE_BY_NAME[name].physical
        if rng is None:
            continue
        v = max(physical_value(name, profile.get(name), nominal.get(name)), 1e-12)
        lo, hi = math.log(rng[0]), math.log(rng[1])
        d = max(lo - math.log(v), math.log(v) - hi, 0.0)
        out[name] = -0.5 * (d / PRIOR_TAIL) ** 2
    return out
