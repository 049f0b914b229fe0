"""tools/removed_objects.py authors the objects the paper removed through the CLI, and a sweep
includes them: the 60 mm box needs a wider palm than the reference one."""

from __future__ import annotations

import json

from tests.tool_loader import load_tool


def _tool():
    return load_tool("removed_objects")


def test_removed_objects_in_a_palm_sweep(cli, tmp_path) -> None:
    cat = tmp_path / "cat"
    tasks = _tool().author(cat)
    assert tasks == [f"{o}/{t}" for o in ("thin_prism", "box_60", "slab_15")
                     for t in ("across", "along", "down")]
    assert _tool().author(cat) == tasks  # a second run leaves them as they are
    out = tmp_path / "s"
    code, _, err = cli("design", "sweep", "--axis", "palm_width=1:1.5:2", "--object", "box_60",
                       "--catalog", cat, "--workers", "1", "--out", out)
    assert code == 0, err
    ref, wide = json.loads((out / "sweep.json").read_text())["hands"]
    assert ref["feasible"] == 0 and all(t["reason"] for t in ref["tasks"])
    assert wide["feasible"] == 3  # the 90 mm palm plans every task of the box
