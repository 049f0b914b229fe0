"""The planner model files the package ships are read without validation at start-up
(vftwin.model.rules.load_model uses `trusted`), so each must be a valid vftwin-model/1 record
and read as the same record either way."""

from __future__ import annotations

import pytest

from vftwin.model.rules import MODELS_DIR, PlannerModel, known_models, load_model
from vftwin.schemas.model import ModelFile
from vftwin.schemas.trusted import trusted
from vftwin.storage import read_json


@pytest.mark.parametrize("name", known_models())
def test_shipped_model_file_validates_and_reads_the_same(name: str) -> None:
    data = read_json(MODELS_DIR / f"{name}.json")
    checked = ModelFile.model_validate(data)
    fast = trusted(ModelFile, data)
    assert fast == checked
    assert fast.model_fields_set == checked.model_fields_set
    m = load_model(name)
    assert isinstance(m, PlannerModel)
    assert m.name == checked.name == name
    assert (m.rules.rotation_landing, m.rules.closed_chain) == (
        checked.rules.rotation_landing, checked.rules.closed_chain)
    assert m.disabled_constraints == tuple(checked.disabled_constraints)


def test_the_default_and_reference_models_are_shipped() -> None:
    assert {"physics", "reference"} <= set(known_models())
