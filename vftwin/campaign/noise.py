"""Noise profiles (`vftwin-noise/1`): distributions of the twin's physical parameters.

A profile names a distribution for any of the twin's parameters (PARAM_KEYS); a parameter it
does not name stays at its nominal value. `relative: true` multiplies the nominal value (the
hand file's pad friction, the object file's friction), otherwise the drawn number is the value.

    {"dist": "const", "value": x}
    {"dist": "uniform", "low": a, "high": b}
    {"dist": "normal", "mean": m, "std": s, "clip": [lo, hi]}     # clip optional

`grasp_offset` is a 3-vector (m): `value`, `low`, `high`, `mean` and `std` may be numbers
(same for each axis) or lists of three.
"""

from __future__ import annotations

import json
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vftwin.errors import InputError, NotFoundError

NOISE_SCHEMA = "vftwin-noise/1"
PARAM_KEYS = (
    "pad_mu_high",
    "pad_mu_low",
    "object_mu",
    "mass_scale",
    "size_scale",
    "grasp_offset",
    "finger_noise",
    "arm_noise",
)
VECTOR_KEYS = {"grasp_offset": 3}
# Physical floors: friction cannot be negative, a body cannot vanish.
FLOORS = {"pad_mu_high": 0.0, "pad_mu_low": 0.0, "object_mu": 0.0,
          "mass_scale": 0.01, "size_scale": 0.01}  # fmt: skip
DISTS = {"const": ("value",), "uniform": ("low", "high"), "normal": ("mean", "std")}


def shipped_noise_dir() -> Path:
    return Path(__file__).resolve().parents[1] / "data" / "noise"


@dataclass(frozen=True)
class NoiseProfile:
    name: str
    description: str
    params: dict[str, dict[str, Any]]
    source: str = ""

    @property
    def is_nominal(self) -> bool:
        """True when no parameter is drawn: trials then run with the twin's nominal world."""
        return not self.params

    def to_json(self) -> dict[str, Any]:
        return {
            "schema": NOISE_SCHEMA,
            "name": self.name,
            "description": self.description,
            "params": self.params,
        }


def nominal_params(plan: dict[str, Any]) -> dict[str, Any]:
    """The nominal value of every parameter for this plan's hand and object."""
    hand = plan.get("hand_spec") or {}
    obj = plan.get("object_spec") or {}
    fr = hand.get("friction") or {}
    return {
        "pad_mu_high": float(fr.get("high", 1.0)),
        "pad_mu_low": float(fr.get("low", 0.05)),
        "object_mu": float(obj.get("friction", 1.0)),
        "mass_scale": 1.0,
        "size_scale": 1.0,
        "grasp_offset": [0.0, 0.0, 0.0],
        "finger_noise": 0.0,
        "arm_noise": 0.0,
    }


def sample_params(profile: NoiseProfile, seed: int, plan: dict[str, Any]) -> dict[str, Any]:
    """Every parameter, drawn for one trial.

    Each parameter has its own random stream (seed, parameter name), so adding a parameter
    to a profile does not change the draws of the others.
    """
    values = nominal_params(plan)
    for key, spec in profile.params.items():
        rng = np.random.default_rng([seed, zlib.crc32(key.encode())])
        n = VECTOR_KEYS.get(key)
        drawn = _draw(spec, rng, n or 1)
        if spec.get("relative"):
            nom = np.asarray(values[key], dtype=float)
            drawn = drawn * (nom if n else float(nom))
        if key in FLOORS:
            drawn = np.maximum(drawn, FLOORS[key])
        values[key] = [float(x) for x in drawn] if n else float(drawn[0])
    return values


def _draw(spec: dict[str, Any], rng: np.random.Generator, n: int) -> np.ndarray:
    def arg(name: str) -> np.ndarray:
        return np.broadcast_to(np.asarray(spec[name], dtype=float), (n,))

    dist = spec["dist"]
    if dist == "const":
        out = np.array(arg("value"), dtype=float)
    elif dist == "uniform":
        out = rng.uniform(arg("low"), arg("high"))
    else:
        out = rng.normal(arg("mean"), arg("std"))
    if "clip" in spec:
        lo, hi = spec["clip"]
        out = np.clip(out, lo, hi)
    return np.asarray(out, dtype=float)


# -- files ---------------------------------------------------------------------------------
def profile_from_json(d: Any, where: str) -> NoiseProfile:
    if not isinstance(d, dict) or d.get("schema") != NOISE_SCHEMA:
        got = d.get("schema") if isinstance(d, dict) else type(d).__name__
        raise InputError(
            f"not a noise profile: schema must be {NOISE_SCHEMA!r}, got {got!r}", where
        )
    name = d.get("name")
    if not isinstance(name, str) or not name:
        raise InputError("a noise profile needs a non-empty 'name'", where)
    params = d.get("params", {})
    if not isinstance(params, dict):
        raise InputError("'params' must be an object", where)
    for key, spec in params.items():
        _check_spec(key, spec, f"{where}: params.{key}")
    return NoiseProfile(name, str(d.get("description", "")), dict(params), where)


def _check_spec(key: str, spec: Any, where: str) -> None:
    if key not in PARAM_KEYS:
        raise InputError(f"unknown parameter (known: {', '.join(PARAM_KEYS)})", where)
    if not isinstance(spec, dict) or spec.get("dist") not in DISTS:
        raise InputError(f"needs 'dist', one of {', '.join(DISTS)}", where)
    n = VECTOR_KEYS.get(key, 1)
    for field in DISTS[spec["dist"]]:
        if field not in spec:
            raise InputError(f"{spec['dist']} needs {field!r}", where)
        v = spec[field]
        vals = v if isinstance(v, list) else [v]
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in vals):
            raise InputError(f"{field!r} must be a number or a list of numbers", where)
        if isinstance(v, list) and len(v) != n:
            raise InputError(f"{field!r} must have {n} entries", where)
    if spec["dist"] == "uniform" and np.any(np.asarray(spec["low"]) > np.asarray(spec["high"])):
        raise InputError("uniform needs low <= high", where)
    if spec["dist"] == "normal" and np.any(np.asarray(spec["std"]) < 0):
        raise InputError("normal needs std >= 0", where)
    if "clip" in spec:
        c = spec["clip"]
        if not (isinstance(c, list) and len(c) == 2 and c[0] <= c[1]):
            raise InputError("'clip' must be [low, high] with low <= high", where)


def load_profile_file(path: Path | str) -> NoiseProfile:
    path = Path(path)
    try:
        d = json.loads(path.read_text())
    except OSError as e:
        raise InputError(f"cannot read noise profile: {e.strerror}", str(path)) from None
    except json.JSONDecodeError as e:
        raise InputError(f"invalid JSON: {e}", str(path)) from None
    return profile_from_json(d, str(path))


def noise_path(dirs: Sequence[Path | str] | None = None) -> list[Path]:
    """User folders (``--noise-dir``) first, the shipped profiles last."""
    return [Path(d) for d in (dirs or [])] + [shipped_noise_dir()]


def profile_names(dirs: Sequence[Path | str] | None = None) -> list[str]:
    names: set[str] = set()
    for d in noise_path(dirs):
        if d.is_dir():
            names.update(p.stem for p in d.glob("*.json"))
    return sorted(names)


def load_profile(name_or_path: str, dirs: Sequence[Path | str] | None = None) -> NoiseProfile:
    """A profile by name (searched in `dirs`, then the shipped ones) or by file path."""
    p = Path(name_or_path)
    if p.suffix == ".json" or len(p.parts) > 1:
        if not p.is_file():
            raise NotFoundError(f"no noise profile file {str(p)!r}")
        return load_profile_file(p)
    for d in noise_path(dirs):
        f = d / f"{name_or_path}.json"
        if f.is_file():
            return load_profile_file(f)
    raise NotFoundError(
        f"no noise profile {name_or_path!r} (known: {', '.join(profile_names(dirs))}); "
        "pass a file path or --noise-dir DIR for your own"
    )
