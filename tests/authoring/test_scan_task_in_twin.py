"""A task whose goals come from a marked scan, planned and simulated in the twin end to end."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from tests.authoring.test_regions_from_points import SHIPPED, copy_object, write_scan

Cli = Callable[..., tuple[int, str, str]]


@pytest.mark.slow
def test_goals_from_a_marked_scan_are_planned_and_simulated(
    cli: Cli, tmp_catalog: Path, tmp_path: Path
) -> None:
    copy_object("square_prism", tmp_catalog, strip=True)
    scan = tmp_path / "band.ply"  # blue tape wrapped round the middle: faces 1 to 4
    band = SHIPPED.load("square_prism")
    write_scan(scan, band, {f: 6000 for f in "1234"}, lambda p: np.abs(p[:, 2]) < 0.03,
               (30, 60, 220), seed=11)
    code, out, err = cli("regions", "add", "square_prism", "band", "--from-points", scan,
                         "--color", "30,60,220", "--catalog", tmp_catalog)
    assert code == 0, err
    assert "named band_f1, band_f2, band_f3, band_f4" in out
    code, out, err = cli(
        "tasks", "add", "square_prism", "scan", "--left-face", "1", "--distal", "-1,0,0",
        "--d-left", "0.1", "--d-right", "0.1", "--z", "0.02",
        "--goal", "band_f1", "--goal", "band_f3", "--catalog", tmp_catalog,
    )
    assert code == 0, err
    plan_file = tmp_path / "plan.json"
    code, out, err = cli("plan", "square_prism/scan", "-o", plan_file, "--json",
                         "--catalog", tmp_catalog)
    assert code == 0, err
    plan = json.loads(plan_file.read_text())
    assert plan["status"] == "solved" and plan["goals"] == ["band_f1", "band_f3"]
    code, out, err = cli("simulate", plan_file, "--json")
    assert code == 0, err
    trial = json.loads(out)
    assert not trial["dropped"], trial["drop_reason"]
    assert trial["executed_steps"] == trial["n_steps"] == len(plan["steps"])
    assert min(trial["final"]["overlap"].values()) >= 0.9  # measured in the twin
