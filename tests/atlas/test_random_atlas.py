"""`tools/feasibility_atlas.py --random N`: random objects of the planner benchmark, with
tasks, in the atlas, and its agreement per object class (tiny budget)."""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from tests.tool_loader import load_tool
from vftwin.model.catalog import Catalog
from vftwin.model.hand import load_hand
from vftwin.planner import bench_objects as bo


def _tool() -> ModuleType:
    return load_tool("feasibility_atlas")


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("random_atlas")
    cat = out / "cat"
    rc = _tool().main(["--random", "2", "--seed", "101", "--budget", "1", "--family", "slide",
                       "--write", str(cat), "--out", str(out / "a.json")])
    assert rc == 0
    return json.loads((out / "a.json").read_text()), cat


def test_objects_are_the_benchmarks_draws_with_tasks(run) -> None:
    doc, cat = run
    specs = bo.random_specs(2, [2, 2], np.random.default_rng(101), load_hand("reference"))
    assert [s["name"] for _, s in specs] == list(doc["objects"])
    assert doc["random"]["classes"] == {s["name"]: c for c, s in specs}
    for _, s in specs:  # written as catalog objects, their tasks included
        obj = Catalog([cat]).load(s["name"])
        assert set(obj.tasks) == set(s["tasks"]) and len(obj.tasks) == 2


def test_agreement_per_class_adds_up(run) -> None:
    doc, _ = run
    by_class = doc["by_class"]
    assert set(by_class) == {"box", "regular_prism", "all"}
    for name, cls in doc["random"]["classes"].items():
        own = doc["objects"][name]["families"]["all"]
        assert by_class[cls]["all"]["samples"] == own["samples"]  # one object per class
    pooled = by_class["all"]["all"]
    assert pooled["samples"] == sum(r["families"]["all"]["samples"]
                                    for r in doc["objects"].values())
    assert pooled["feasible_success"] == sum(by_class[c]["all"]["feasible_success"]
                                             for c in ("box", "regular_prism"))
    if pooled["model_feasible"]:
        lo, hi = pooled["feasible_success_interval"]
        assert lo <= pooled["feasible_success_share"] <= hi


@pytest.mark.parametrize("args, says", [
    (["--random", "1", "--classes", "blob"], "no such object class"),
    (["square_prism", "--random", "1"], "not both"),
    (["--random", "0"], ">= 1"),
])
def test_bad_random_arguments_exit_2(args, says, capsys) -> None:
    assert _tool().main(args) == 2
    assert says in capsys.readouterr().err


def test_an_existing_random_folder_is_refused(tmp_path, capsys) -> None:
    (tmp_path / "r000_box").mkdir()
    assert _tool().main(["--random", "1", "--write", str(tmp_path)]) == 2
    assert "exist already" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["r000_box"]


def test_summarise_pools_runs_of_several_seeds(run, tmp_path, capsys) -> None:
    doc, _ = run
    other = {**doc, "seed": 202}  # the same objects under another seed: a second run
    files = [tmp_path / "a.json", tmp_path / "b.json"]
    for f, d in zip(files, (doc, other), strict=True):
        f.write_text(json.dumps(d))
    out = tmp_path / "pooled.json"
    assert _tool().main(["--summarise", *map(str, files), "--out", str(out)]) == 0
    assert "4 objects, 2 classes" in capsys.readouterr().out
    pooled = json.loads(out.read_text())
    one, both = doc["by_class"]["all"]["all"], pooled["by_class"]["all"]["all"]
    assert both["samples"] == 2 * one["samples"]
    assert both["feasible_success"] == 2 * one["feasible_success"]
    assert [r["seed"] for r in pooled["runs"]] == [101, 202]


def test_summarise_refuses_a_file_twice_and_a_non_atlas(run, tmp_path, capsys) -> None:
    doc, _ = run
    f = tmp_path / "a.json"
    f.write_text(json.dumps(doc))
    assert _tool().main(["--summarise", str(f), str(f)]) == 2
    assert "in two files" in capsys.readouterr().err
    g = tmp_path / "g.json"
    g.write_text("{}")
    assert _tool().main(["--summarise", str(g)]) == 2
    assert "not an atlas document" in capsys.readouterr().err
