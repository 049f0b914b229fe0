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

import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vftwin.errors import InputError, NotFoundError
from vftwin.schemas.noise import NOISE_SCHEMA, NoiseFile
from vftwin.schemas.noise_parameters import NOISE_PARAMETERS
from vftwin.schemas.validate import parse
from vftwin.storage import read_json
from vftwin.twin.params import PERTURBATIONS, TwinParams

PARAM_KEYS = PERTURBATIONS  # a new one: docs/architecture.md, "Add a noise parameter"
VECTOR_KEYS = {p.name: p.axes for p in NOISE_PARAMETERS if p.axes > 1}
# Physical floors: friction cannot be negative, a body cannot vanish.
FLOORS = {p.name: p.floor for p in NOISE_PARAMETERS if p.floor is not None}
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
    obj = plan.get("object_spec") or {}
    tp = TwinParams.from_dict(0, plan.get("hand_spec") or {}, None,
                              object_mu=float(obj.get("friction", 1.0)))
    rec = tp.record()
    return {k: rec[k] for k in PARAM_KEYS}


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
    """A noise profile validated against the schema (vftwin.schemas.noise)."""
    rec = parse(NoiseFile, d, where)
    params = {k: v for k, v in d.get("params", {}).items()}
    for key in params:
        n = VECTOR_KEYS.get(key, 1)
        dist = getattr(rec.params, key)
        for fname in DISTS[dist.dist]:
            v = getattr(dist, fname)
            if isinstance(v, list) and len(v) != n:
                raise InputError(f"expected a number{' or 3 numbers' if n == 3 else ''}, "
                                 "got a list", f"{where}: params.{key}.{fname}")
    return NoiseProfile(rec.name, rec.description, params, where)


def load_profile_file(path: Path | str) -> NoiseProfile:
    return profile_from_json(read_json(path, "noise profile"), str(path))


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
