"""Named planner models: which rule each part of the transition model follows, read from the
data files `vftwin/data/models/NAME.json` (schema vftwin-model/1, vftwin.schemas.model).

`reference` is the paper's model (MODEL.md), `physics` the default (docs/model.md, "Named
models"). A problem holds its model's rules as `problem.rules` (a `ModelRules`); the physics
constraints a model switches off are its `disabled_constraints`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from vftwin.errors import NotFoundError
from vftwin.schemas.model import MODEL_SCHEMA, ModelFile  # noqa: F401 (re-exported)
from vftwin.schemas.trusted import trusted
from vftwin.storage import read_json

MODELS_DIR = Path(__file__).resolve().parents[1] / "data" / "models"
DEFAULT_MODEL = "physics"
REFERENCE_MODEL = "reference"


@dataclass(frozen=True)
class ModelRules:
    """The rules of a model that live inside primitives (not constraints)."""

    rotation_landing: str = "reference"  # "reference" (d +- l) | "rolling"
    closed_chain: str = "reference"  # "reference" (proximal corner) | "touching"

    @property
    def rolling(self) -> bool:
        return self.rotation_landing == "rolling"

    def key(self) -> tuple[str, str]:
        return (self.rotation_landing, self.closed_chain)


@dataclass(frozen=True)
class PlannerModel:
    name: str
    description: str
    rules: ModelRules
    disabled_constraints: tuple[str, ...]


REFERENCE_RULES = ModelRules()


def known_models() -> list[str]:
    return sorted(p.stem for p in MODELS_DIR.glob("*.json"))


_CACHE: dict[str, PlannerModel] = {}


def load_model(name: str = DEFAULT_MODEL) -> PlannerModel:
    """The named model (a file of vftwin/data/models/); NotFoundError names the known ones."""
    if name in _CACHE:
        return _CACHE[name]
    p = MODELS_DIR / f"{name}.json"
    if "/" in name or "\\" in name or not p.is_file():
        raise NotFoundError(f"no planner model {name!r} (known: {', '.join(known_models())})")
    # a file the package ships (MODELS_DIR only), so read as its own record, without building
    # ModelFile's validator at every start-up: tests/schemas/test_shipped_models.py validates each
    rec = trusted(ModelFile, read_json(p, "model file"))
    m = PlannerModel(rec.name, rec.description,
                     ModelRules(rec.rules.rotation_landing, rec.rules.closed_chain),
                     tuple(rec.disabled_constraints))
    _CACHE[name] = m
    return m
