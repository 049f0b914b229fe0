"""The shipped catalog matches the paper's task file; bad catalog input fails clearly."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.planner.helpers import run_cli
from vftwin.errors import InputError
from vftwin.model.catalog import Catalog

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "tests" / "data" / "paper_tasks.json"  # the authors' tasks and plans


def paper() -> dict:
    return json.loads(PAPER.read_text())


def test_every_paper_task_is_in_the_catalog():
    ids = set(Catalog().task_ids())
    assert {t["id"] for t in paper()["tasks"]} <= ids
    assert len(Catalog().names()) >= 6


def test_catalog_faces_match_the_paper():
    cat = Catalog()
    for name, pobj in paper()["objects"].items():
        obj = cat.load(name)
        assert set(obj.faces) == set(pobj["faces"])
        for fid, f in pobj["faces"].items():
            assert obj.faces[fid].normal == pytest.approx(f["normal"], abs=1e-6)
            got = sorted(map(tuple, obj.faces[fid].vertices.round(6).tolist()))
            want = sorted(map(tuple, [[round(x, 6) for x in p] for p in f["vertices"]]))
            assert got == want
        assert obj.parallel_pairs(), name


def test_build_catalog_is_reproducible():
    if not PAPER.exists():
        pytest.skip("paper task file not present")
    r = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "build_catalog.py"), "--check"]
        + ["--paper", str(PAPER)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.fixture
def user_catalog(tmp_path):
    src = ROOT / "objects" / "square_prism"
    dst = tmp_path / "cat" / "my_box"
    shutil.copytree(src, dst)
    spec = json.loads((dst / "object.json").read_text())
    spec["name"] = "my_box"
    (dst / "object.json").write_text(json.dumps(spec))
    return tmp_path / "cat", dst / "object.json", spec


def _write(f: Path, spec: dict) -> None:
    f.write_text(json.dumps(spec))


def test_user_catalog_via_option_and_env(user_catalog, capsys, monkeypatch):
    cat, _, _ = user_catalog
    rc, out, _ = run_cli(capsys, ["tasks", "list", "my_box", "--catalog", str(cat), "--json"])
    assert rc == 0 and "my_box/1" in out
    monkeypatch.setenv("VFTWIN_CATALOG", str(cat))
    assert "my_box" in Catalog().names()


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda s: s.__setitem__("faces", "nope"), "faces"),
        (
            lambda s: s["regions"]["goal1_f1"].__setitem__(
                "polygon", [[0.0, 0.0], [0.2, 0.0], [0.2, 0.01]]
            ),
            "not inside face",
        ),
        (
            lambda s: s["regions"]["goal1_f1"].__setitem__(
                "polygon", [[0.0, 0.0], [0.01, 0.0], [0.002, 0.002], [0.0, 0.01]]
            ),
            "not convex",
        ),
        (lambda s: s["regions"]["goal1_f1"].__setitem__("face", "9"), "does not exist"),
        (lambda s: s["faces"]["1"].__setitem__("normal", [0, 1, 0]), "face 1"),
        (lambda s: s.__setitem__("schema", "other/9"), "schema"),
        (lambda s: s["tasks"]["1"].__setitem__("goals", ["missing"]), "goal region 'missing'"),
    ],
)
def test_malformed_object_gives_one_clear_line(user_catalog, capsys, mutate, message):
    cat, f, spec = user_catalog
    mutate(spec)
    _write(f, spec)
    rc, out, err = run_cli(capsys, ["objects", "show", "my_box", "--catalog", str(cat)])
    assert rc != 0
    assert message in err
    assert err.strip().count("\n") == 0, err  # one line
    assert "Traceback" not in err


def test_invalid_json(user_catalog, capsys):
    cat, f, _ = user_catalog
    f.write_text("{ not json")
    rc, _, err = run_cli(capsys, ["objects", "show", "my_box", "--catalog", str(cat)])
    assert rc != 0 and "not valid JSON" in err and str(f) in err


def test_unknown_task_and_object(capsys):
    rc, _, err = run_cli(capsys, ["plan", "square_prism/99"])
    assert rc != 0 and "no task '99'" in err
    rc, _, err = run_cli(capsys, ["plan", "no_such_thing/1"])
    assert rc != 0 and "no object 'no_such_thing'" in err


def test_start_outside_joint_limits(user_catalog, capsys):
    cat, f, spec = user_catalog
    spec["tasks"]["1"]["start"]["d_left"] = 0.03
    spec["tasks"]["1"]["start"]["d_right"] = 0.12
    _write(f, spec)
    rc, _, err = run_cli(capsys, ["plan", "my_box/1", "--catalog", str(cat)])
    assert rc == 3 and "joint limits" in err and err.count("\n") == 1


def test_start_outside_d_range(user_catalog, capsys):
    cat, f, spec = user_catalog
    spec["tasks"]["1"]["start"]["d_left"] = 0.2
    _write(f, spec)
    rc, _, err = run_cli(capsys, ["plan", "my_box/1", "--catalog", str(cat)])
    assert rc == 3 and "outside the hand's range" in err


def test_region_loader_rejects_directly():
    from vftwin.model.catalog import Catalog as C

    obj = C().load("square_prism")
    from vftwin.model.objects import region_polygon

    with pytest.raises(InputError, match="at least 3"):
        region_polygon(obj.faces["1"], [[0, 0], [0.01, 0]], "here")
