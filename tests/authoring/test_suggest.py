"""`vftwin tasks suggest` and what `objects new` says about the faces the hand can hold."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest

from vftwin.authoring.suggest import hold_summary, holdable_pairs, z_grid
from vftwin.model.catalog import Catalog
from vftwin.model.hand import load_hand

Cli = Callable[..., tuple[int, str, str]]


@pytest.fixture
def tall_box(cli: Cli, tmp_catalog: Path) -> Path:
    """A 40 x 50 x 60 mm box with goals on the upper half of faces 4 and 2 and a task whose
    start at z = 0 puts the pad centre 30 mm above the table: below the 40 mm a move needs,
    and the goals need the pads 15 mm higher."""
    c = ["--catalog", str(tmp_catalog)]
    for args in (
        ["objects", "new", "tb", "--box", "0.04", "0.05", "0.06"],
        ["regions", "add", "tb", "top4", "--face", "4", "--rect", "-0.025", "0", "0.025", "0.03"],
        ["regions", "add", "tb", "top2", "--face", "2", "--rect", "-0.025", "0", "0.025", "0.03"],
        ["tasks", "add", "tb", "z0", "--left-face", "4", "--distal", "0,1,0", "--d-left", "0.07",
         "--d-right", "0.07", "--z", "0", "--goal", "top4", "--goal", "top2"],
    ):
        code, out, err = cli(*args, *c)
        assert code == 0, err
    return tmp_catalog


def test_suggest_finds_a_start_where_z0_blocks_moves(cli: Cli, tall_box: Path) -> None:
    c = ["--catalog", str(tall_box)]
    code, out, err = cli("plan", "tb/z0", "--json", *c)
    doc = json.loads(out)
    assert code == 3 and doc["status"] == "infeasible"
    assert "a move needs the pad centre 40 mm above the table" in doc["message"]

    code, out, err = cli("tasks", "suggest", "tb", "--goal", "top4", "--goal", "top2",
                         "--d", "0.07", "--add", "first", "--json", *c)
    assert code == 0, err
    doc = json.loads(out)
    best = doc["feasible"][0]
    assert best["status"] == "solved" and best["cost"] > 0
    costs = [f["cost"] for f in doc["feasible"]]
    assert costs == sorted(costs)
    assert best["z"] > 0  # higher than the blocked start
    # none of the feasible starts is the blocked one
    assert not any(f["left_face"] == "4" and f["distal"] == [0.0, 1.0, 0.0] and f["z"] == 0
                   for f in doc["feasible"])
    assert doc["ruled_out"]  # faces 1-3 and 5-6 cannot reach goals on faces 2 and 4 here
    assert all(isinstance(v, str) and v for v in doc["ruled_out"].values())
    # the added task plans, at the suggested cost
    assert doc["added"] == "tb/first"
    code, out, err = cli("plan", "tb/first", "--json", *c)
    plan = json.loads(out)
    assert code == 0 and plan["status"] == "solved"
    assert plan["cost"] == pytest.approx(best["cost"])
    task = Catalog([tall_box]).load("tb").tasks["first"]
    assert task.start.z == pytest.approx(best["z"])


def test_suggest_bad_goal_is_one_line(cli: Cli, tall_box: Path) -> None:
    code, out, err = cli("tasks", "suggest", "tb", "--goal", "nope", "--catalog", str(tall_box))
    assert code == 2 and "nope" in err and len(err.strip().splitlines()) == 1


def test_objects_new_names_the_pairs_and_warns(cli: Cli, tmp_catalog: Path) -> None:
    c = ["--catalog", str(tmp_catalog)]
    code, out, err = cli("objects", "new", "pent", "--regular-prism", "5", "--side", "0.03",
                         "--height", "0.06", *c)
    assert code == 0, err
    assert "the hand can hold face pairs" in out
    assert "none of the side faces" in err and "no parallel face" in err
    code, out, err = cli("objects", "new", "wide", "--box", "0.15", "0.03", "0.05", *c)
    assert code == 0, err
    assert "not 2-4 (no finger angles" in out and "150.0 mm wide" in out
    assert "warning" not in err  # faces 1-3 (30 mm) are side faces the hand holds


def test_holdable_pairs_follow_the_hand() -> None:
    hand = load_hand("reference")
    from vftwin.model.objects import object_from_spec
    from vftwin.planner.bench_objects import box_spec

    narrow = object_from_spec(box_spec("n", 0.03, 0.04, 0.05))
    assert all(p.holdable for p in holdable_pairs(narrow, hand))
    line, warn = hold_summary(holdable_pairs(narrow, hand))
    assert warn is None and "1-3" in line


def test_z_grid_keeps_both_ends() -> None:
    assert z_grid(-0.015, 0.03) == [-0.015, -0.01, 0.0, 0.01, 0.02, 0.03]
    assert z_grid(0.0, 0.0) == [0.0]
    assert z_grid(0.01, 0.0) == []
