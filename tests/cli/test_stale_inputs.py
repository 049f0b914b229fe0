"""Issue 34: stale or mismatched inputs are named (vftwin/model/identity.py): `simulate` of a
plan whose object was edited since says what changed; `vftwin next` refuses a measured state
of another object, or of another version of the plan's object."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.cli.test_edits_keep_work import make_cube, ok
from tests.planner.helpers import run_cli
from vftwin.model.identity import catalog_changes, object_changes, object_digest


def test_digest_is_the_physical_content_only() -> None:
    spec = {"name": "a", "description": "x", "mass": 1, "friction": 0.5,
            "faces": {"1": {"n": [0, 0, 1]}}, "tasks": {}}
    same = {**spec, "description": "y", "mass": 1.0, "tasks": {"t": {}}, "preview": "p.png"}
    assert object_digest(spec) == object_digest(same)
    assert object_digest(spec) != object_digest({**spec, "mass": 1.5})
    assert object_digest(spec) != object_digest({**spec, "faces": {"1": {"n": [0, 1, 0]}}})
    assert object_changes(spec, {**spec, "mass": 1.5}) == ["mass 1 -> 1.5"]
    assert object_changes(spec, same) == []
    with_r = {**spec, "regions": {"g": {"face": 1}}}
    assert object_changes(with_r, spec, ["g"]) == ["region g removed"]
    assert object_changes(with_r, {**spec, "regions": {"g": {"face": 2}}}, ["g"]) == ["region g"]
    assert object_changes(with_r, {**spec, "regions": {"h": {}}}, []) == []


def _plan(capsys, tmp_path: Path) -> Path:
    make_cube(capsys)
    out = tmp_path / "up.json"
    ok(capsys, ["plan", "cube/up", "-o", str(out)])
    return out


def test_an_edited_object_makes_its_plans_stale(capsys, data_dir: Path,  # noqa: F811
                                                tmp_path: Path) -> None:
    out = _plan(capsys, tmp_path)
    doc = json.loads(out.read_text())
    assert catalog_changes(doc) == []
    ok(capsys, ["tasks", "add", "cube", "other", "--left-face", "4", "--distal", "0,1,0",
                "--d-left", "0.1", "--d-right", "0.1", "--goal", "top1", "--goal", "top3"])
    assert catalog_changes(doc) == []  # another task: the plan is still current
    ok(capsys, ["objects", "edit", "cube", "--mass", "0.1", "--friction", "0.4"])
    assert catalog_changes(doc) == ["mass 0.05 -> 0.1", "inertia", "friction 0.7 -> 0.4"]


@pytest.mark.slow
def test_simulate_warns_with_what_changed(capsys, data_dir: Path,  # noqa: F811
                                         tmp_path: Path) -> None:
    out = _plan(capsys, tmp_path)
    ok(capsys, ["objects", "edit", "cube", "--mass", "0.1"])
    rc, res, err = run_cli(capsys, ["simulate", str(out), "--json"])
    assert rc == 0, err
    warn = [ln for ln in err.splitlines() if ln.startswith("warning:")]
    said = "'cube' has changed since this plan was made (mass 0.05 -> 0.1, inertia)"
    assert len(warn) == 1 and said in warn[0] and "vftwin plan cube/up" in warn[0], err
    # the twin ran the plan's own copy, and its measured states say which
    planned = object_digest(json.loads(out.read_text())["object_spec"])
    states = [s["measured"] for s in json.loads(res)["steps"] if s.get("measured")]
    assert states and all(m["object"] == "cube" and m["object_digest"] == planned
                          for m in states), states[:1]
