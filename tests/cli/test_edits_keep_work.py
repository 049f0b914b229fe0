"""Issue 34: edits keep work, lifecycle commands, one units policy for what users type."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.planner.helpers import one_error as fails
from tests.planner.helpers import run_cli
from vftwin.model.catalog import Catalog

BOX = ["--box", "0.03", "0.03", "0.08"]
TASK = ["--left-face", "4", "--distal", "0,1,0", "--d-left", "0.1", "--d-right", "0.1"]


def ok(capsys, args: list[str]) -> str:
    rc, out, err = run_cli(capsys, args)
    assert rc == 0, err
    return out


def make_cube(capsys) -> None:
    ok(capsys, ["objects", "new", "cube", *BOX, "--mass", "0.05", "--friction", "0.7"])
    for r, f in (("top1", "1"), ("top3", "3")):
        ok(capsys, ["regions", "add", "cube", r, "--face", f, "--rect", "-0.015", "0.02",
                    "0.015", "0.04"])
    ok(capsys, ["tasks", "add", "cube", "up", *TASK, "--goal", "top1", "--goal", "top3"])


def spec(data_dir: Path) -> dict:
    return json.loads((data_dir / "objects" / "cube" / "object.json").read_text())


def test_already_exists_names_what_force_does(capsys, data_dir: Path) -> None:
    make_cube(capsys)
    line = fails(capsys, ["objects", "new", "cube", *BOX])
    assert "2 region(s) (top1, top3) and 1 task(s) (up)" in line
    assert "objects edit cube" in line and "--discard-tasks" in line
    assert "keeping the regions and tasks that still fit" in line


def test_force_keeps_what_fits(capsys, data_dir: Path) -> None:
    make_cube(capsys)
    out = ok(capsys, ["objects", "new", "cube", "--box", "0.035", "0.035", "0.08", "--force"])
    assert "kept 2 region(s) and 1 task(s)" in out
    s = spec(data_dir)
    assert set(s["regions"]) == {"top1", "top3"} and set(s["tasks"]) == {"up"}
    assert s["friction"] == 0.7  # not given again: kept
    assert s["shape"]["size"] == [0.035, 0.035, 0.08]


def test_force_refuses_to_lose_tasks_unless_told(capsys, data_dir: Path) -> None:
    make_cube(capsys)
    before = spec(data_dir)
    line = fails(capsys, ["objects", "new", "cube", "--box", "0.03", "0.03", "0.05", "--force"])
    assert "would lose region(s) top1" in line and "task(s) up" in line
    assert "--discard-tasks" in line and "nothing was changed" in line
    assert spec(data_dir) == before
    out = ok(capsys, ["objects", "new", "cube", "--box", "0.03", "0.03", "0.05", "--force",
                      "--discard-tasks"])
    assert "discarded region(s) top1" in out
    assert spec(data_dir)["tasks"] == {} and spec(data_dir)["regions"] == {}


def test_discard_tasks_needs_force(capsys, data_dir: Path) -> None:
    fails(capsys, ["objects", "new", "cube", *BOX, "--discard-tasks"])


def test_objects_edit_mass_and_friction(capsys, data_dir: Path) -> None:
    make_cube(capsys)
    before = spec(data_dir)
    ok(capsys, ["objects", "edit", "cube", "--mass", "0.1", "--friction", "0.4"])
    after = spec(data_dir)
    assert after["mass"] == 0.1 and after["friction"] == 0.4
    assert after["inertia"][0][0] == pytest.approx(2 * before["inertia"][0][0], rel=1e-5)
    assert after["tasks"] == before["tasks"] and after["regions"] == before["regions"]
    assert "did you mean 52 g" in fails(capsys, ["objects", "edit", "cube", "--mass", "52"])
    fails(capsys, ["objects", "edit", "cube"])
    assert "shipped" in fails(capsys, ["objects", "edit", "square_prism", "--mass", "0.1"])


def test_tasks_remove_and_regions_remove_hint(capsys, data_dir: Path) -> None:
    make_cube(capsys)
    line = fails(capsys, ["regions", "remove", "cube", "top1"])
    assert "`vftwin tasks remove cube/up`" in line and "--force" in line
    ok(capsys, ["tasks", "remove", "cube/up"])
    assert spec(data_dir)["tasks"] == {}
    ok(capsys, ["regions", "remove", "cube", "top1"])
    fails(capsys, ["tasks", "remove", "cube/up"])  # NotFoundError: exit 2, one line
    assert "shipped" in fails(capsys, ["tasks", "remove", "square_prism/1"])


def test_objects_remove_needs_yes_when_not_empty(capsys, data_dir: Path) -> None:
    make_cube(capsys)
    line = fails(capsys, ["objects", "remove", "cube"])
    assert "--yes" in line and "top1" in line and "up" in line
    assert (data_dir / "objects" / "cube").is_dir()
    ok(capsys, ["objects", "remove", "cube", "--yes"])
    assert not (data_dir / "objects" / "cube").exists()
    assert list((data_dir / "objects").iterdir()) == []  # nothing half deleted left beside
    ok(capsys, ["objects", "new", "empty", *BOX])
    ok(capsys, ["objects", "remove", "empty"])  # nothing in it: no --yes needed
    assert "shipped" in fails(capsys, ["objects", "remove", "square_prism", "--yes"])
    assert "cube" not in Catalog().names()


def test_version(capsys) -> None:
    from importlib.metadata import version

    out = ok(capsys, ["--version"])
    assert out.startswith(f"vftwin {version('vftwin')} ")


def test_plugins_uninstall_unknown_and_vftwin(capsys) -> None:
    assert "no installed plugin distribution" in fails(
        capsys, ["plugins", "uninstall", "nothing_like_this"])
    assert "vftwin itself" in fails(capsys, ["plugins", "uninstall", "vftwin"])


def test_plugins_uninstall_runs_pip_on_the_right_distribution(capsys, monkeypatch) -> None:
    from vftwin.cli import plugin_cmds

    class Ep:
        group, name = "vftwin", "wiggle"

    class Dist:
        metadata = {"Name": "vftwin-wiggle"}
        entry_points = [Ep()]

    import importlib.metadata

    monkeypatch.setattr(importlib.metadata, "distributions", lambda: [Dist()])
    ran: list[list[str]] = []

    def fake_run(cmd, **kw):  # noqa: ANN001, ANN003, ANN202
        ran.append(cmd)
        return subprocess.CompletedProcess(cmd, 0, "", "")

    monkeypatch.setattr(plugin_cmds.subprocess, "run", fake_run)
    out = ok(capsys, ["plugins", "uninstall", "wiggle"])
    assert ran == [[sys.executable, "-m", "pip", "uninstall", "--yes", "--quiet",
                    "vftwin-wiggle"]]
    assert "uninstalled vftwin-wiggle" in out


# -- one units policy ----------------------------------------------------------------------


def test_mass_in_grams_is_caught(capsys, data_dir: Path) -> None:
    line = fails(capsys, ["objects", "new", "heavy", *BOX, "--mass", "52"])
    assert "did you mean 52 g? pass --mass 0.052" in line
    assert "g/cm^3" in fails(capsys, ["objects", "new", "light", *BOX, "--density", "1.24"])
    fails(capsys, ["objects", "new", "slippy", *BOX, "--friction", "-1"])


def test_box_in_mm_is_caught(capsys, data_dir: Path) -> None:
    assert "did you mean 30 mm? pass 0.03" in fails(
        capsys, ["objects", "new", "mm", "--box", "30", "30", "80"])


def test_polygon_and_points3d_in_mm_get_a_hint(capsys, data_dir: Path) -> None:
    ok(capsys, ["objects", "new", "cube", *BOX])
    line = fails(capsys, ["regions", "add", "cube", "r", "--face", "2", "--polygon",
                          "0,0 10,0 10,10"])
    assert "did you mean 10 mm?" in line
    line = fails(capsys, ["regions", "add", "cube", "r", "--points3d",
                          "15,0,0 15,10,0 15,0,10"])
    assert "did you mean 15 mm?" in line
    assert "did you mean 15 mm?" in fails(capsys, ["objects", "new", "p", "--prism",
                                                    "0,0 30,0 15,20", "--height", "0.05"])


def test_rect_below_min_contact_area_is_refused(capsys, data_dir: Path) -> None:
    ok(capsys, ["objects", "new", "cube", *BOX])
    line = fails(capsys, ["regions", "add", "cube", "tiny", "--face", "2", "--rect", "0", "0",
                          "0.005", "0.005"])
    assert "25.0 mm²" in line and "minimum contact area 100 mm²" in line
    assert "tiny" not in spec(data_dir)["regions"]


def test_units_module_fraction() -> None:
    from vftwin.errors import InputError
    from vftwin.units import check_fraction

    assert check_fraction(0.1, "--tolerance") == 0.1
    with pytest.raises(InputError, match="did you mean 10 %"):
        check_fraction(10, "--tolerance")


def test_grasp_distances_and_tolerances_in_mm_get_a_hint(capsys, data_dir: Path) -> None:
    ok(capsys, ["objects", "new", "cube", *BOX])
    ok(capsys, ["regions", "add", "cube", "top1", "--face", "1", "--rect", "-0.015", "0.02",
                "0.015", "0.04"])
    line = fails(capsys, ["tasks", "add", "cube", "t", "--left-face", "4", "--distal", "0,1,0",
                          "--d-left", "100", "--d-right", "0.1", "--goal", "top1"])
    assert "did you mean 100 mm? pass --d-left 0.1" in line
    line = fails(capsys, ["tasks", "add", "cube", "t", *TASK, "--z", "20", "--goal", "top1"])
    assert "did you mean 20 mm? pass --z 0.02" in line
    line = fails(capsys, ["regions", "add", "cube", "q", "--points3d",
                          "0.015,0,0 0.015,0.01,0 0.015,0,0.01", "--tolerance", "2"])
    assert "did you mean 2 mm? pass --tolerance 0.002" in line


def test_plugins_install_builds_in_isolation_without_bdist_wheel(monkeypatch) -> None:
    """A plain venv's setuptools 65 without `wheel` has no bdist_wheel: no
    --no-build-isolation there (pip then builds with its own setuptools and wheel)."""
    import importlib.metadata
    import importlib.util

    from vftwin.cli import plugin_cmds

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda n, *a: None if n == "wheel" else real(n, *a))
    monkeypatch.setattr(importlib.metadata, "version", lambda n: "65.5.0")
    assert plugin_cmds._can_build_here() is False
    monkeypatch.setattr(importlib.metadata, "version", lambda n: "70.1.0")
    assert plugin_cmds._can_build_here() is True
