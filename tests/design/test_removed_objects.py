"""tools/removed_objects.py authors the objects the paper removed through the CLI, and a sweep
includes them: the 60 mm box needs a wider palm than the reference one."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def load_tool():
    spec = importlib.util.spec_from_file_location("removed_objects",
                                                  ROOT / "tools" / "removed_objects.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_removed_objects_in_a_palm_sweep(cli, tmp_path) -> None:
    cat = tmp_path / "cat"
    tasks = load_tool().author(cat)
    assert tasks == [f"{o}/{t}" for o in ("thin_prism", "box_60", "slab_15")
                     for t in ("across", "along", "down")]
    assert load_tool().author(cat) == tasks  # a second run leaves them as they are
    out = tmp_path / "s"
    code, _, err = cli("design", "sweep", "--axis", "palm_width=1:1.5:2", "--object", "box_60",
                       "--catalog", cat, "--workers", "1", "--out", out)
    assert code == 0, err
    ref, wide = json.loads((out / "sweep.json").read_text())["hands"]
    assert ref["feasible"] == 0 and all(t["reason"] for t in ref["tasks"])
    assert wide["feasible"] == 3  # the 90 mm palm plans every task of the box
