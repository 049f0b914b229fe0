"""The JSON Schema files in docs/schemas/ are those the models generate, and every file
vftwin ships or writes validates against its schema."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vftwin.schemas import FILE_SCHEMAS, HandFile, NoiseFile, ObjectFile, PlanFile, parse
from vftwin.schemas.generate import SCHEMAS_DIR, doc_tables, schema_documents
from vftwin.schemas.noise_parameters import NOISE_PARAMETERS

ROOT = Path(__file__).resolve().parents[2]


def test_docs_schemas_are_current() -> None:
    """Regenerate with `python -m vftwin.schemas` after changing a model."""
    docs = schema_documents()
    assert sorted(docs) == sorted(p.name for p in SCHEMAS_DIR.glob("*.schema.json"))
    for name, text in docs.items():
        assert (SCHEMAS_DIR / name).read_text() == text, f"docs/schemas/{name} is stale"


def test_docs_noise_tables_are_current() -> None:
    """The docs' noise-parameter tables are the declaration's (`python -m vftwin.schemas`)."""
    for path, text in doc_tables().items():
        assert path.read_text() == text, f"docs/{path.name}: the generated table is stale"
        assert all(f"`{p.name}`" in text for p in NOISE_PARAMETERS), path.name


def test_formats_md_references_every_schema() -> None:
    text = (ROOT / "docs" / "formats.md").read_text()
    for name in FILE_SCHEMAS:
        assert f"schemas/{name}" in text, name


@pytest.mark.parametrize("path", sorted((ROOT / "objects").glob("*/object.json")),
                         ids=lambda p: p.parent.name)
def test_shipped_objects_validate(path: Path) -> None:
    parse(ObjectFile, json.loads(path.read_text()), str(path))


def test_shipped_hands_and_noise_profiles_validate() -> None:
    for p in (ROOT / "vftwin" / "data" / "hands").glob("*.json"):
        parse(HandFile, json.loads(p.read_text()), str(p))
    for p in (ROOT / "vftwin" / "data" / "noise").glob("*.json"):
        parse(NoiseFile, json.loads(p.read_text()), str(p))


def test_unknown_keys_and_bad_values_name_the_field() -> None:
    from vftwin.errors import InputError

    spec = json.loads((ROOT / "objects" / "square_prism" / "object.json").read_text())
    spec["tasks"]["1"]["start"]["d_left"] = "abc"
    with pytest.raises(InputError) as e:
        parse(ObjectFile, spec, "square_prism/object.json")
    assert str(e.value) == ("square_prism/object.json: tasks.1.start.d_left: expected a finite "
                            "number of metres > 0 and <= 10, got 'abc'")
    spec["tasks"]["1"]["start"]["d_left"] = 0.1
    spec["tasks"]["1"]["start"]["d_lfet"] = 0.1
    with pytest.raises(InputError, match=r"tasks.1.start.d_lfet: unknown key 'd_lfet'"):
        parse(ObjectFile, spec, "square_prism/object.json")


def test_planner_plans_are_plan_files(tmp_path: Path) -> None:
    """What `vftwin plan` writes is what the plan schema and check accept, in full."""
    from vftwin.planner.api import plan
    from vftwin.twin.plan_check import check_plan

    doc = plan("hexagonal_prism_short/1").to_json()
    rec = check_plan(doc, "plan.json")
    assert isinstance(rec, PlanFile) and len(rec.steps) == len(doc["steps"]) > 0
    assert rec.model_dump(mode="json", by_alias=True, exclude_unset=True) == doc


def test_plan_records_round_trip_what_the_twin_reads() -> None:
    from tests.twin.handplans import make_plan
    from vftwin.twin.plan_check import check_plan

    doc = json.loads(json.dumps(make_plan("square_prism", "1", ["slide_left_up", "move_up"])))
    rec = check_plan(doc)
    back = rec.model_dump(mode="json", by_alias=True, exclude_unset=True)
    assert back == doc
    assert rec.steps[0].command().pads.right == "high"
