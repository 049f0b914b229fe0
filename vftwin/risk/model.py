"""The success model as data: a logistic regression's standardisation, coefficients and
intercept in JSON (vftwin/data/success/HAND.json, written by tools/fit_success_model.py),
read back and evaluated with numpy. Never a pickle."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from vftwin.errors import InputError, NotFoundError
from vftwin.risk.features import FAMILIES, INPUTS, column_names, row

SUCCESS_SCHEMA = "vftwin-success-model/1"
DATA_DIR = Path(__file__).resolve().parents[1] / "data" / "success"
P_MIN = 1e-4  # predictions are clipped to [P_MIN, 1 - P_MIN]: -log p stays finite


@dataclass(frozen=True)
class SuccessModel:
    """p(success | family, features) = sigmoid(b + sum_i w_i (x_i - mean_i) / scale_i);
    a family the model has not seen gets `base_rate` (the training samples' share)."""

    hand: str
    planner_model: str
    columns: tuple[str, ...]
    mean: tuple[float, ...]
    scale: tuple[float, ...]
    coef: tuple[float, ...]
    intercept: float
    base_rate: float
    families: tuple[str, ...]
    doc: dict[str, Any]

    def p_success(self, family: str, feats: dict[str, float]) -> float:
        if family not in self.families:
            p = self.base_rate
        else:
            x = row(family, feats)
            z = self.intercept + sum(
                w * (v - m) / s
                for w, v, m, s in zip(self.coef, x, self.mean, self.scale, strict=True)
            )
            p = 1.0 / (1.0 + math.exp(-z)) if z > -700 else 0.0
        return min(1.0 - P_MIN, max(P_MIN, p))


def model_from_doc(doc: Any, where: str) -> SuccessModel:
    """The model of a success-model document; InputError naming `where` when it is not one."""
    if not isinstance(doc, dict) or doc.get("schema") != SUCCESS_SCHEMA:
        raise InputError(f"{where}: not a success model (schema {SUCCESS_SCHEMA})")
    try:
        cols = tuple(str(c) for c in doc["columns"])
        vals = [tuple(float(x) for x in doc[k]) for k in ("mean", "scale", "coef")]
        out = SuccessModel(
            str(doc["hand"]),
            str(doc["planner_model"]),
            cols,
            *vals,
            float(doc["intercept"]),
            float(doc["base_rate"]),
            tuple(str(f) for f in doc["families"]),
            doc,
        )
    except (KeyError, TypeError, ValueError) as e:
        raise InputError(f"{where}: a success model field is missing or wrong: {e}") from None
    if (
        cols != tuple(column_names())
        or any(f not in FAMILIES for f in out.families)
        or not len(out.mean) == len(out.scale) == len(out.coef) == len(cols)
    ):
        raise InputError(
            f"{where}: its columns are not this vftwin's features "
            f"({', '.join(INPUTS)}); rebuild it with tools/fit_success_model.py"
        )
    nums = [*out.mean, *out.scale, *out.coef, out.intercept, out.base_rate]
    if (
        not all(math.isfinite(x) for x in nums)
        or min(out.scale) <= 0
        or not 0 <= out.base_rate <= 1
    ):
        raise InputError(f"{where}: non-finite numbers, a scale <= 0 or a base rate outside 0..1")
    return out


def model_path(hand: str) -> Path:
    return DATA_DIR / f"{hand}.json"


@lru_cache(maxsize=8)
def load_success_model(hand: str) -> SuccessModel:
    """The success model of a hand (vftwin/data/success/HAND.json); NotFoundError when the
    hand has none."""
    p = model_path(hand)
    if not p.is_file():
        known = ", ".join(sorted(q.stem for q in DATA_DIR.glob("*.json"))) or "none"
        raise NotFoundError(
            f"no success model for hand {hand!r} (known: {known}); fit one "
            "with tools/fit_success_model.py"
        )
    try:
        doc = json.loads(p.read_text())
    except (OSError, ValueError) as e:
        raise InputError(f"{p}: cannot read the success model: {e}") from None
    return model_from_doc(doc, str(p))


def find_success_model(hand: str) -> SuccessModel | None:
    """The hand's success model, or None when it has none."""
    return load_success_model(hand) if model_path(hand).is_file() else None
