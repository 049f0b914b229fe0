"""The authoring commands through `vftwin.cli.main.main`, in a temporary catalog."""

from __future__ import annotations

import json
import shlex
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from tests.authoring.conftest import box_cloud, snapshot
from vftwin.model.catalog import Catalog

Cli = Callable[..., tuple[int, str, str]]


def _write_inputs(folder: Path) -> dict[str, Path]:
    import open3d as o3d
    import trimesh

    files = {}
    octagon = trimesh.creation.cylinder(radius=0.02, height=0.05, sections=8)
    files["obj"] = folder / "octagon.obj"
    files["obj"].write_text(trimesh.exchange.obj.export_obj(octagon))
    box_mm = o3d.geometry.TriangleMesh.create_box(30.0, 20.0, 60.0)
    box_mm.compute_triangle_normals()
    files["stl"] = folder / "box_mm.stl"
    o3d.io.write_triangle_mesh(str(files["stl"]), box_mm)
    cloud = o3d.geometry.PointCloud(
        o3d.utility.Vector3dVector(box_cloud((0.03, 0.025, 0.07), 4000, 0.0002, 1))
    )
    files["ply"] = folder / "scan.ply"
    o3d.io.write_point_cloud(str(files["ply"]), cloud, write_ascii=True)
    return files


KINDS = {
    "box": ["--box", "0.03", "0.02", "0.08"],
    "prism": [
        "--prism",
        "0,0 0.03,0 0.04,0.012 0.03,0.024 0,0.024 -0.01,0.012",
        "--height",
        "0.06",
    ],
    "hexagon": ["--regular-prism", "6", "--side", "0.02", "--height", "0.07"],
    "curved": ["--box", "0.03", "0.02", "0.08", "--round-edges", "0.004", "--mass", "0.05"],
    "curved_prism": [
        "--prism",
        "0,0 0.03,0 0.03,0.025 0,0.025",
        "--height",
        "0.07",
        "--round-edges",
        "0.003",
    ],
    "octagon_obj": ["--from-mesh", "{obj}"],
    "box_stl": ["--from-mesh", "{stl}", "--scale", "0.001", "--density", "1240"],
    "scan_ply": ["--from-mesh", "{ply}"],
}


def _side_pair(desc: dict) -> tuple[dict, dict]:
    faces = {f["id"]: f for f in desc["faces"]}
    for p in desc["parallel_pairs"]:
        if abs(p["normal"][2]) < 0.5:
            return faces[p["faces"][0]], faces[p["faces"][1]]
    raise AssertionError("no side pair")


def _polygon_arg(face: dict) -> str:
    """The whole face, as a --polygon in its frame (the planner then solves at once)."""
    return " ".join(f"{u!r},{v!r}" for u, v in face["polygon"])


@pytest.mark.parametrize("kind", list(KINDS))
def test_author_regions_task_and_plan(
    kind: str, cli: Cli, tmp_catalog: Path, tmp_path: Path
) -> None:
    from vftwin.authoring.describe import describe_object

    files = _write_inputs(tmp_path)
    args = [a.format(**{k: str(v) for k, v in files.items()}) for a in KINDS[kind]]
    code, out, err = cli("objects", "new", kind, *args, "--catalog", tmp_catalog)
    assert code == 0, err
    folder = tmp_catalog / kind
    assert {p.name for p in folder.iterdir()} == {"object.json", "mesh.obj", "preview.png"}
    obj = Catalog([tmp_catalog]).load(kind)
    desc = describe_object(obj)
    json.dumps(desc)
    left, right = _side_pair(desc)
    for face in (left, right):
        code, _, err = cli(
            "regions",
            "add",
            kind,
            f"up{face['id']}",
            "--face",
            face["id"],
            "--polygon",
            _polygon_arg(face),
            "--catalog",
            tmp_catalog,
        )
        assert code == 0, err
    code, out, _ = cli("regions", "list", kind, "--json", "--catalog", tmp_catalog)
    assert [r["name"] for r in json.loads(out)["regions"]] == [
        f"up{left['id']}",
        f"up{right['id']}",
    ]
    distal = [-x for x in left["frame"]["u_axis"]]  # horizontal, across the face
    code, _, err = cli(
        "tasks",
        "add",
        kind,
        "1",
        "--left-face",
        left["id"],
        "--distal",
        ",".join(repr(x) for x in distal),
        "--d-left",
        "0.1",
        "--d-right",
        "0.1",
        "--z",
        "0",
        "--goal",
        f"up{left['id']}",
        "--goal",
        f"up{right['id']}",
        "--catalog",
        tmp_catalog,
    )
    assert code == 0, err
    task = Catalog([tmp_catalog]).load(kind).tasks["1"]
    assert task.start.right_face == right["id"]
    doc = _plan(cli, f"{kind}/1", tmp_catalog)
    assert doc["status"] == "solved", doc.get("status")


def _plan(cli: Cli, task_id: str, catalog: Path) -> dict:
    code, out, err = cli("plan", task_id, "--json", "--catalog", catalog)
    if code != 0 and "No such command" in err:  # the plan command has not landed yet
        from vftwin.planner.api import plan

        return plan(task_id, catalog_dirs=[catalog]).to_json()
    assert code == 0, err
    return json.loads(out)


def test_env_catalog_and_force(
    cli: Cli, tmp_catalog: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("VFTWIN_CATALOG", str(tmp_catalog))
    assert cli("objects", "new", "thing", "--box", "0.03", "0.03", "0.03")[0] == 0
    before = snapshot(tmp_catalog)
    code, _, err = cli("objects", "new", "thing", "--box", "0.04", "0.03", "0.03")
    assert code != 0 and "already exists" in err and "--force" in err
    assert len(err.strip().splitlines()) == 1
    assert snapshot(tmp_catalog) == before
    assert cli("objects", "new", "thing", "--box", "0.04", "0.03", "0.03", "--force")[0] == 0
    assert np.ptp(Catalog().load("thing").vertices[:, 0]) == pytest.approx(0.04)
    code, _, err = cli("objects", "new", "square_prism", "--box", "0.04", "0.03", "0.03")
    assert code != 0 and "already exists" in err  # a shipped name counts too


def _flat_obj(path: Path) -> None:
    path.write_text("v 0 0 0\nv 0.03 0 0\nv 0 0.03 0\nv 0.03 0.03 0\nf 1 2 3\nf 2 4 3\n")


def _tetra_obj(path: Path) -> None:
    path.write_text(
        "v 0 0 0\nv 0.03 0 0\nv 0 0.03 0\nv 0 0 0.03\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    )


BAD_NEW = {
    "non-convex prism": (
        ["--prism", "0,0 0.04,0 0.02,0.01 0.02,0.04", "--height", "0.03"],
        "not convex",
    ),
    "degenerate mesh": (["--from-mesh", "{flat}"], "degenerate mesh"),
    "no parallel pair": (["--from-mesh", "{tetra}"], "no pair of parallel faces"),
    "missing file": (["--from-mesh", "{missing}"], "no such file"),
    "two kinds": (["--box", "0.03", "0.02", "0.08", "--regular-prism", "6"], "exactly one"),
    "radius too big": (["--box", "0.03", "0.02", "0.08", "--round-edges", "0.02"], "flat face"),
    "millimetres": (["--box", "30", "20", "80"], "metres"),
}


@pytest.mark.parametrize("case", list(BAD_NEW))
def test_bad_objects_give_one_line_and_leave_the_catalog(
    case: str, cli: Cli, tmp_catalog: Path, tmp_path: Path
) -> None:
    _flat_obj(tmp_path / "flat.obj")
    _tetra_obj(tmp_path / "tetra.obj")
    assert (
        cli("objects", "new", "keep", "--box", "0.03", "0.02", "0.08", "--catalog", tmp_catalog)[0]
        == 0
    )
    before = snapshot(tmp_catalog)
    args, why = BAD_NEW[case]
    paths = {
        "flat": tmp_path / "flat.obj",
        "tetra": tmp_path / "tetra.obj",
        "missing": tmp_path / "nope.stl",
    }
    args = [a.format(**{k: str(v) for k, v in paths.items()}) for a in args]
    code, out, err = cli("objects", "new", "bad", *args, "--catalog", tmp_catalog)
    assert code != 0
    assert why in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("error: ")
    assert snapshot(tmp_catalog) == before
    assert not any(p.name.startswith(".") for p in tmp_catalog.iterdir())  # no leftovers


def _task_add(
    task: str = "2",
    left_face: str = "4",
    distal: str = "0,1,0",
    d_left: str = "0.1",
    d_right: str = "0.1",
    goal: str = "g1",
    z: str | None = None,
) -> str:
    """The command line adding task `task` to the authored box b, its z only when given."""
    at = "" if z is None else f" --z {z}"
    return (
        f"tasks add b {task} --left-face {left_face} --distal {distal} --d-left {d_left} "
        f"--d-right {d_right}{at} --goal {goal}"
    )


# each bad edit's command line (shlex-split) and what its one error line says
BAD_EDIT = {
    "region off its face": (
        "regions add b r --face 3 --rect -0.015 0.02 0.025 0.04",
        "not inside face 3",
    ),
    "non-convex region": (
        "regions add b r --face 3 --polygon '-0.01,0 0.01,0 0,0.005 0.01,0.01 -0.01,0.01'",
        "not convex",
    ),
    "empty region": ("regions add b r --face 3 --rect 0 0 0 0.01", "empty"),
    "unknown face": ("regions add b r --face 9 --rect 0 0 0.01 0.01", "does not exist"),
    "existing region": ("regions add b g1 --face 1 --rect 0 0 0.01 0.01", "already exists"),
    "remove used region": ("regions remove b g1", "goal of task"),
    "distal not in face": (_task_add(distal="1,1,0"), "not perpendicular"),
    "face without opposite": (_task_add(left_face="9"), "does not exist"),
    "d out of range": (_task_add(d_left="0.2"), "outside the hand's range"),
    "pads miss the face": (_task_add(z="0.07"), "does not touch"),
    "unknown goal": (_task_add(goal="nope"), "not defined"),
    "existing task": (_task_add(task="1"), "already exists"),
}


@pytest.fixture
def authored_box(cli: Cli, tmp_catalog: Path) -> Path:
    for args in (
        "objects new b --box 0.03 0.02 0.08",
        "regions add b g1 --face 1 --rect -0.015 0.02 0.015 0.04",
        "regions add b g3 --face 3 --rect -0.015 0.02 0.015 0.04",
        _task_add(task="1", z="0") + " --goal g3",
    ):
        code, _, err = cli(*shlex.split(args), "--catalog", tmp_catalog)
        assert code == 0, err
    return tmp_catalog


@pytest.mark.parametrize("case", list(BAD_EDIT))
def test_bad_edits_give_one_line_and_leave_the_catalog(
    case: str, cli: Cli, authored_box: Path
) -> None:
    before = snapshot(authored_box)
    args, why = BAD_EDIT[case]
    code, _, err = cli(*shlex.split(args), "--catalog", authored_box)
    assert code != 0
    assert why in err, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("error: ")
    assert snapshot(authored_box) == before


def test_infeasible_start_is_rejected_by_the_planner(cli: Cli, authored_box: Path) -> None:
    before = snapshot(authored_box)
    code, _, err = cli(
        "tasks",
        "add",
        "b",
        "2",
        "--left-face",
        "4",
        "--distal",
        "0,1,0",
        "--d-left",
        "0.03",
        "--d-right",
        "0.12",
        "--goal",
        "g1",
        "--catalog",
        authored_box,
    )
    assert code == 3, err  # InfeasibleError
    assert len(err.strip().splitlines()) == 1
    assert snapshot(authored_box) == before


def test_authored_box_task_plans_through_the_cli(cli: Cli, authored_box: Path) -> None:
    doc = _plan(cli, "b/1", authored_box)  # start on faces 4/2, goals on the tops of 1/3
    assert doc["status"] == "solved"
    assert len(doc.get("actions", doc.get("steps", []))) > 5


def test_region_remove_and_render(cli: Cli, authored_box: Path, tmp_path: Path) -> None:
    assert (
        cli(
            "regions",
            "add",
            "b",
            "spare",
            "--face",
            "5",
            "--rect",
            "-0.01",
            "-0.005",
            "0.01",
            "0.005",
            "--catalog",
            authored_box,
        )[0]
        == 0
    )
    assert "spare" in Catalog([authored_box]).load("b").regions
    code, out, err = cli("regions", "remove", "b", "spare", "--catalog", authored_box)
    assert code == 0, err
    assert "spare" not in Catalog([authored_box]).load("b").regions
    png = tmp_path / "b.png"
    code, out, err = cli(
        "objects", "render", "b", "-o", png, "--task", "1", "--catalog", authored_box
    )
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_authored_box_is_simulated_in_the_twin(
    cli: Cli, authored_box: Path, tmp_path: Path
) -> None:
    plan_file = tmp_path / "plan.json"
    code, _, err = cli("plan", "b/1", "-o", plan_file, "--catalog", authored_box)
    assert code == 0, err
    code, out, err = cli("simulate", plan_file, "--json")
    assert code == 0, err
    trial = json.loads(out)
    assert trial["object"] == "b" and trial["executed_steps"] == trial["n_steps"]
