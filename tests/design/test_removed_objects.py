"""tools/removed_objects.py authors the objects the paper removed through the CLI, and a sweep
includes them: the 60 mm box needs a wider palm than the reference one."""

from __future__ import annotations

import json

import pytest

from tests.tool_loader import load_tool


def _tool():
    return load_tool("removed_objects")



def _sweep_box(cli, cat, out, *args):
    """`vftwin design sweep ARGS` over the 60 mm box of catalog `cat`, one worker."""
    return cli("design", "sweep", *args, "--object", "box_60", "--catalog", cat, "--workers",
               "1", "--out", out)

def test_removed_objects_in_a_palm_sweep(cli, tmp_path) -> None:
    cat = tmp_path / "cat"
    tasks = _tool().author(cat)
    assert tasks == [
        *(
            f"{o}/{t}"
            for o in ("thin_prism", "box_60", "slab_15")
            for t in ("across", "along", "down")
        ),
        "thin_prism_tall/pivot_strip",
        "box_tall/pivot_strip",
    ]
    assert _tool().author(cat) == tasks  # a second run leaves them as they are
    out = tmp_path / "s"
    code, _, err = _sweep_box(cli, cat, out, "--axis", "palm_width=1:1.5:2")
    assert code == 0, err
    ref, wide = json.loads((out / "sweep.json").read_text())["hands"]
    assert ref["feasible"] == 0 and all(t["reason"] for t in ref["tasks"])
    assert wide["feasible"] == 3  # the 90 mm palm plans every task of the box


def test_a_sweep_over_the_actuated_palms_range(cli, tmp_path) -> None:
    """An axis over palm_actuation.range.1 (the widest palm the drive reaches): the 60 mm
    box needs the palm widened to 90 mm, so a drive that stops at 60 mm plans none of its
    tasks and one that reaches 90 mm plans all three, with palm steps."""
    cat = tmp_path / "cat"
    _tool().author(cat)
    out = tmp_path / "s"
    code, _, err = _sweep_box(cli, cat, out, "--hand", "reference_actuated_palm", "--axis",
                              "palm_actuation.range.1=0.06,0.09")
    assert code == 0, err
    short, long = json.loads((out / "sweep.json").read_text())["hands"]
    assert short["values"] == {"palm_actuation.range.1": 0.06} and short["feasible"] == 0
    assert long["feasible"] == 3
    plan = json.loads(
        next((out / "hands" / long["id"] / "campaign" / "plans").glob("box_60__*.json")).read_text()
    )
    assert plan["hand_spec"]["palm_actuation"]["range"] == [0.03, 0.09]
    assert any(s["primitive"] == "palm_widen" for s in plan["steps"])


def test_the_search_finds_a_task_no_fixed_palm_does(tmp_path, monkeypatch) -> None:
    """box_tall held by its 60 mm faces, a quarter turn and a pivot onto the top strips of
    its 30 mm faces: the roll needs the palm widened, the pivot a narrower palm than the
    roll's, so every fixed palm of the sweep fails and the actuated one solves it; a task a
    fixed palm does (the thin prism's `along`, on the same search) is not reported."""
    tool = _tool()
    cat = tmp_path / "cat"
    tool.author(cat)
    box = ("box", "2", (0, -1, 0), 0.09, 0.09, 0.035, ("strip1", "strip3"))
    along = ("along", "1", (-1, 0, 0), 0.08, 0.08, 0.01, ("up2", "up4"))
    monkeypatch.setattr(
        tool, "candidates", lambda name, size, grid: iter([box] if name == "box_tall" else [along])
    )
    found = tool.search(cat, ["thin_prism", "box_tall"], emit=lambda line: None)
    (row,) = found
    assert row["object"] == "box_tall" and row["task"] == "box"
    assert {0.06, 0.09} <= set(row["fixed_palms_holding_start"])  # they hold it, and fail
    assert row["actions"][-1] == "pivot" and "palm_widen" in row["actions"]
    assert "palm_narrow" in row["actions"] and len(row["palm_widths"]) >= 3


def test_a_task_only_the_actuated_palm_does_holds_in_the_twin(tmp_path) -> None:
    """box_tall/pivot_strip: the reference (fixed) palm has no plan; the actuated palm's plan
    widens, turns, narrows and pivots, and the nominal twin keeps the box through it with
    both contacts in the goals (the gate of `vftwin simulate --gate`)."""
    from vftwin.campaign.gate import trial_gate
    from vftwin.planner.api import plan
    from vftwin.twin.trial import run_trial

    cat = tmp_path / "cat"
    _tool().author(cat)
    assert plan("box_tall/pivot_strip", catalog_dirs=[cat]).status == "infeasible"
    p = plan("box_tall/pivot_strip", catalog_dirs=[cat], hand="reference_actuated_palm")
    assert p.status == "solved"
    widths = [s.params["palm_width"] for s in p.steps if s.primitive.startswith("palm_")]
    assert max(widths) == pytest.approx(0.09) and widths[-1] < max(widths)
    r = run_trial(p, arm="panda", seed=0, params=None)
    assert trial_gate(r)["passed"], trial_gate(r)["reasons"]
