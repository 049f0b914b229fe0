"""New objects go to the per-user catalog (never the shipped one); what the CLI prints in
metres can be typed back; authoring commands take --json; `objects render` writes JPEG."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import numpy as np
import pytest

from tests.planner.helpers import run_cli
from vftwin.model.catalog import Catalog, shipped_catalog, user_catalog

ROOT = Path(__file__).resolve().parents[2]


def shipped_snapshot() -> dict[str, float]:
    return {str(p): p.stat().st_mtime for p in sorted(shipped_catalog().rglob("*"))}


def test_tests_never_use_the_real_user_folder() -> None:
    import platformdirs

    real = platformdirs.user_data_path("vftwin", appauthor=False)
    assert not str(user_catalog()).startswith(str(real))  # tests/conftest.py sets the override


def test_objects_new_goes_to_the_user_catalog(capsys, data_dir: Path) -> None:
    before = shipped_snapshot()
    rc, out, err = run_cli(capsys, ["objects", "new", "my_box", "--box", "0.03", "0.03", "0.05",
                                    "--json"])  # fmt: skip
    assert rc == 0, err
    assert json.loads(out)["created"] == str(data_dir / "objects" / "my_box")
    assert (data_dir / "objects" / "my_box" / "object.json").is_file()
    assert shipped_snapshot() == before  # the shipped catalog stays as shipped
    rc, out, _ = run_cli(capsys, ["objects", "list", "--json"])
    listing = json.loads(out)
    assert listing["catalog_path"] == [str(data_dir / "objects"), str(shipped_catalog())]
    assert listing["new_objects_go_to"] == str(data_dir / "objects")
    assert "my_box" in [o["name"] for o in listing["objects"]]
    rc, out, _ = run_cli(capsys, ["objects", "list"])
    assert f"`vftwin objects new` writes into {data_dir / 'objects'}" in out


def test_user_catalog_is_searched_before_the_shipped_one(data_dir: Path, tmp_path) -> None:
    extra = tmp_path / "extra"
    extra.mkdir()
    assert Catalog([extra]).dirs == [extra, data_dir / "objects", shipped_catalog()]
    assert Catalog().user_dir == data_dir / "objects"
    assert Catalog([extra]).user_dir == extra


def test_a_shipped_name_is_refused_even_with_force(capsys, data_dir: Path) -> None:
    for force in ([], ["--force"]):
        rc, out, err = run_cli(capsys, ["objects", "new", "square_prism", "--box", "0.03", "0.03",
                                        "0.05", *force])  # fmt: skip
        assert (rc, out) == (2, "")
        assert "shipped object" in err and "hide it and its tasks" in err
    assert not (data_dir / "objects" / "square_prism").exists()


def test_shadowing_another_folder_says_so(capsys, data_dir: Path, tmp_path) -> None:
    extra = tmp_path / "extra"
    assert run_cli(capsys, ["objects", "new", "cube", "--box", "0.03", "0.03", "0.03"])[0] == 0
    rc, _, err = run_cli(capsys, ["objects", "new", "cube", "--box", "0.03", "0.03", "0.04",
                                  "--catalog", str(extra), "--force"])  # fmt: skip
    assert rc == 0  # a --catalog folder that does not exist yet is created by objects new
    assert f"will hide the one in {data_dir / 'objects'}" in err


def test_printed_regions_can_be_typed_back(capsys, data_dir: Path) -> None:
    """`regions list` prints metres in the form `regions add --polygon` takes."""
    assert run_cli(capsys, ["objects", "new", "slab", "--box", "0.03", "0.04", "0.05"])[0] == 0
    rc, out, err = run_cli(capsys, ["regions", "add", "slab", "r1", "--face", "1",
                                    "--rect", "-0.01", "-0.01", "0.01", "0.015", "--json"])
    assert rc == 0, err
    added = json.loads(out)
    assert added["area_m2"] == pytest.approx(0.02 * 0.025)
    _, listing, _ = run_cli(capsys, ["regions", "list", "slab"])
    line = next(x for x in listing.splitlines() if x.startswith("r1"))
    assert "m²" in line and "mm" not in line
    polygon = shlex.split(line.split("polygon (face frame, m) ")[1].split("  goal of")[0])[0]
    rc, out, err = run_cli(capsys, ["regions", "add", "slab", "r2", "--face", "1",
                                    "--polygon", polygon, "--json"])  # fmt: skip
    assert rc == 0, err
    assert np.allclose(json.loads(out)["polygon"], added["polygon"], atol=1e-9)
    _, shown, _ = run_cli(capsys, ["objects", "show", "slab"])
    assert "mm" not in shown and "area m^2" in shown
    rc, out, _ = run_cli(capsys, ["regions", "remove", "slab", "r2", "--json"])
    assert rc == 0 and json.loads(out) == {"object": "slab", "removed": "r2"}


def test_tasks_add_takes_json(capsys, data_dir: Path) -> None:
    assert run_cli(capsys, ["objects", "new", "bar", "--box", "0.03", "0.03", "0.08"])[0] == 0
    assert run_cli(capsys, ["regions", "add", "bar", "g", "--face", "1", "--rect", "-0.015",
                            "-0.04", "0.015", "0.04"])[0] == 0  # fmt: skip
    _, shown, _ = run_cli(capsys, ["objects", "show", "bar", "--json"])
    face = next(f for f in json.loads(shown)["faces"] if f["id"] == "1")
    distal = next(p for p in json.loads(shown)["parallel_pairs"] if "1" in p["faces"])
    d = ",".join(f"{x:g}" for x in distal["distal_directions"][0])
    rc, out, err = run_cli(capsys, ["tasks", "add", "bar", "t", "--left-face", face["id"],
                                    "--distal", d, "--d-left", "0.05", "--d-right", "0.05",
                                    "--goal", "g", "--json"])  # fmt: skip
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["task"] == "bar/t" and doc["goals"] == ["g"] and doc["d_left"] == 0.05


@pytest.mark.parametrize(("suffix", "magic"), [(".jpg", b"\xff\xd8\xff"), (".jpeg", b"\xff\xd8"),
                                               (".png", b"\x89PNG")])  # fmt: skip
def test_render_writes_the_format_its_suffix_names(capsys, tmp_path, suffix, magic) -> None:
    target = tmp_path / f"x{suffix}"
    rc, out, err = run_cli(capsys, ["objects", "render", "square_prism", "-o", str(target),
                                    "--json"])  # fmt: skip
    assert rc == 0, err
    assert target.read_bytes().startswith(magic)
    assert json.loads(out)["file"] == str(target)


def test_render_refuses_an_unknown_suffix(capsys, tmp_path) -> None:
    rc, out, err = run_cli(capsys, ["objects", "render", "square_prism", "-o",
                                    str(tmp_path / "x.gif")])  # fmt: skip
    assert (rc, out) == (2, "")
    assert "PNG (.png) or JPEG (.jpg, .jpeg), not '.gif'" in err
    assert not (tmp_path / "x.gif").exists()
