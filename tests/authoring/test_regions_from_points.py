"""Regions from object-frame points, marked scans and face grids; tasks from a task set."""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import Polygon

from tests.authoring.conftest import snapshot
from vftwin.model.catalog import Catalog

Cli = Callable[..., tuple[int, str, str]]
ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "tests" / "data" / "paper_tasks.json"
SHIPPED = Catalog([])


def paper() -> dict:
    return json.loads(PAPER.read_text())


def copy_object(name: str, catalog: Path, strip: bool = False) -> Path:
    """A copy of a shipped object in a temporary catalog, without its preview (fast edits)."""
    dst = catalog / name
    shutil.copytree(ROOT / "objects" / name, dst)
    spec = json.loads((dst / "object.json").read_text())
    spec.pop("preview", None)
    (dst / "preview.png").unlink()
    if strip:
        spec["regions"], spec["tasks"] = {}, {}
    (dst / "object.json").write_text(json.dumps(spec, indent=1) + "\n")
    return dst


def points_arg(pts: list[list[float]]) -> str:
    return " ".join(",".join(repr(float(x)) for x in p) for p in pts)


@pytest.mark.parametrize("name", list(paper()["objects"]))
def test_paper_goals_from_points3d_equal_the_shipped_regions(
    name: str, cli: Cli, tmp_catalog: Path
) -> None:
    copy_object(name, tmp_catalog)
    shipped = SHIPPED.load(name)
    made = {}
    for gset, per_face in paper()["objects"][name]["goal_sets"].items():
        for fid, pts in per_face.items():
            rname = f"p{gset}_{fid}"
            code, out, err = cli(
                "regions", "add", name, rname, "--points3d", points_arg(pts),
                "--catalog", tmp_catalog,
            )
            assert code == 0, err
            assert f"on face {fid} " in out
            made[rname] = f"goal{gset}_f{fid}"
    assert made
    obj = Catalog([tmp_catalog]).load(name)
    for rname, goal in made.items():
        mine, ref = obj.regions[rname], shipped.regions[goal]
        assert mine.face == ref.face
        assert mine.polygon.symmetric_difference(ref.polygon).area <= 1e-9
        assert abs(mine.polygon.area - ref.polygon.area) <= 1e-9


def test_paper_task_set_imports_in_one_command(cli: Cli, tmp_catalog: Path) -> None:
    names = list(paper()["objects"])
    for n in names:
        copy_object(n, tmp_catalog, strip=True)
    code, out, err = cli("tasks", "import", PAPER, "--json", "--catalog", tmp_catalog)
    assert code == 0, err
    report = json.loads(out)
    assert [o["name"] for o in report["objects"]] == names
    cat = Catalog([tmp_catalog])
    for n in names:
        mine, ref = cat.load(n), SHIPPED.load(n)
        assert set(mine.regions) == set(ref.regions)
        for r in ref.regions.values():
            assert mine.regions[r.name].face == r.face
            assert mine.regions[r.name].polygon.symmetric_difference(r.polygon).area <= 1e-9
        assert set(mine.tasks) == set(ref.tasks)
        for t in ref.tasks.values():
            m = mine.tasks[t.name]
            assert m.start == t.start and sorted(m.goals) == sorted(t.goals)
            ref_no_source = {k: v for k, v in (t.reference or {}).items() if k != "source"}
            assert m.reference == ref_no_source
    before = snapshot(tmp_catalog)  # a second import changes nothing
    code, out, err = cli("tasks", "import", PAPER, "--json", "--catalog", tmp_catalog)
    assert code == 0, err
    assert all(not o["regions_added"] and not o["tasks_added"] for o in json.loads(out)["objects"])
    assert snapshot(tmp_catalog) == before


def test_task_goals_from_points3d(cli: Cli, tmp_catalog: Path) -> None:
    copy_object("square_prism", tmp_catalog, strip=True)
    top = paper()["objects"]["square_prism"]["goal_sets"]["1"]
    code, out, err = cli(
        "tasks", "add", "square_prism", "t", "--left-face", "4", "--distal", "0,1,0",
        "--d-left", "0.1", "--d-right", "0.1",
        "--goal-points3d", points_arg(top["1"]), "--goal-points3d", points_arg(top["3"]),
        "--catalog", tmp_catalog,
    )
    assert code == 0, err
    obj = Catalog([tmp_catalog]).load("square_prism")
    assert obj.tasks["t"].goals == ("t_goal1", "t_goal2")
    assert [obj.regions[g].face for g in obj.tasks["t"].goals] == ["1", "3"]
    ref = SHIPPED.load("square_prism").regions["goal1_f1"].polygon
    assert obj.regions["t_goal1"].polygon.symmetric_difference(ref).area <= 1e-9


# -- marked scans ----------------------------------------------------------------------
def sample_face(face, n: int, rng: np.random.Generator) -> np.ndarray:  # noqa: ANN001
    """n points uniform on a face (object frame)."""
    u0, v0, u1, v1 = face.polygon.bounds
    pts2 = rng.uniform([u0, v0], [u1, v1], (n, 2))
    return face.to_3d(pts2)


def write_scan(
    path: Path, obj, faces: dict[str, int], patch, colour, seed: int, noise: float = 2e-4  # noqa: ANN001
) -> None:
    """A coloured PLY: points on `faces` (count each), `patch(p) -> bool` marks points."""
    import open3d as o3d

    rng = np.random.default_rng(seed)
    pts = np.vstack([sample_face(obj.faces[f], n, rng) for f, n in faces.items()])
    marked = patch(pts)
    cols = np.where(marked[:, None], np.array(colour) / 255.0, np.array([0.55, 0.55, 0.55]))
    pts = pts + rng.normal(0.0, noise, pts.shape)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    cloud.colors = o3d.utility.Vector3dVector(cols)
    o3d.io.write_point_cloud(str(path), cloud)


def corner_patch(p: np.ndarray) -> np.ndarray:
    """Tape over the -y/+z edge of the square prism: faces 1 (side) and 5 (top)."""
    return (p[:, 0] > -0.008) & (p[:, 0] < 0.010) & (p[:, 1] < 0.004) & (p[:, 2] > 0.014)


def iou(a: Polygon, b: Polygon) -> float:
    return a.intersection(b).area / a.union(b).area


def true_patch(obj, fid: str) -> Polygon:  # noqa: ANN001
    """The corner patch on one face, in its frame (a box clipped to the face)."""
    from shapely.geometry import box

    face = obj.faces[fid]
    corners = np.array(
        [[x, y, z] for x in (-0.008, 0.010) for y in (-0.0125, 0.004) for z in (0.014, 0.04)]
    )
    on = np.abs((corners - face.centroid) @ face.normal) < 1e-9
    u, v = face.to_2d(corners[on]).T
    return box(u.min(), v.min(), u.max(), v.max()).intersection(face.polygon)


def test_marked_scan_gives_one_region_per_face(
    cli: Cli, tmp_catalog: Path, tmp_path: Path
) -> None:
    copy_object("square_prism", tmp_catalog, strip=True)
    obj = SHIPPED.load("square_prism")
    scan = tmp_path / "scan.ply"
    write_scan(scan, obj, {"1": 16000, "5": 5000}, corner_patch, (230, 40, 40), seed=7)
    code, out, err = cli(
        "regions", "add", "square_prism", "tape", "--from-points", scan,
        "--color", "230,40,40", "--color-tolerance", "30", "--catalog", tmp_catalog,
    )
    assert code == 0, err
    assert "one region per face, named tape_f1, tape_f5" in out
    assert "rejected" in out and "rms" in out
    mine = Catalog([tmp_catalog]).load("square_prism")
    assert set(mine.regions) == {"tape_f1", "tape_f5"}
    for fid in ("1", "5"):
        r = mine.regions[f"tape_f{fid}"]
        assert r.face == fid
        assert iou(r.polygon, true_patch(obj, fid)) >= 0.95


def test_patch_only_scan_with_a_pose(cli: Cli, tmp_catalog: Path, tmp_path: Path) -> None:
    """A file holding only the patch, in a scanner frame: --transform puts it on the object."""
    import open3d as o3d

    copy_object("square_prism", tmp_catalog, strip=True)
    obj = SHIPPED.load("square_prism")
    rng = np.random.default_rng(3)
    pts = sample_face(obj.faces["2"], 6000, rng)
    pts = pts[(pts[:, 2] > 0.0) & (pts[:, 1] > -0.005)] + rng.normal(0, 2e-4, (1, 3))
    angle = 0.7
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    t = np.array([0.4, -0.1, 0.02])
    scan_pts = pts @ rot.T + t  # p_scan = R p_object + t
    scan = tmp_path / "patch.ply"
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(scan_pts))
    o3d.io.write_point_cloud(str(scan), cloud)
    q = [0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2)]
    pose = tmp_path / "pose.json"
    pose.write_text(json.dumps({"schema": "vftwin-pose/1", "position": t.tolist(),
                                "quaternion_xyzw": q}))
    code, out, err = cli(
        "regions", "add", "square_prism", "p", "--from-points", scan, "--transform", pose,
        "--catalog", tmp_catalog,
    )
    assert code == 0, err
    r = Catalog([tmp_catalog]).load("square_prism").regions["p"]
    assert r.face == "2"
    x = 0.0125
    corners = [[x, -0.005, 0.0], [x, x, 0.0], [x, x, 0.04], [x, -0.005, 0.04]]
    expect = Polygon(obj.faces["2"].to_2d(np.array(corners)))
    assert iou(r.polygon, expect) >= 0.95
    code, _, err = cli(  # without the pose the points are nowhere near the object
        "regions", "add", "square_prism", "q", "--from-points", scan, "--catalog", tmp_catalog,
    )
    assert code == 2 and "--transform" in err


# -- grids -----------------------------------------------------------------------------
def test_grid_cells_cover_the_face(cli: Cli, tmp_catalog: Path) -> None:
    copy_object("hexagonal_prism_tall", tmp_catalog, strip=True)
    code, out, err = cli(
        "regions", "grid", "hexagonal_prism_tall", "--face", "2", "--rows", "3", "--cols", "1",
        "--prefix", "side_", "--json", "--catalog", tmp_catalog,
    )
    assert code == 0, err
    doc = json.loads(out)
    assert [c["name"] for c in doc["regions"]] == [f"side_f2_r{r}c1" for r in (1, 2, 3)]
    obj = Catalog([tmp_catalog]).load("hexagonal_prism_tall")
    face = obj.faces["2"]
    cells = [obj.regions[c["name"]].polygon for c in doc["regions"]]
    assert abs(sum(c.area for c in cells) - face.polygon.area) < 1e-10
    assert cells[0].centroid.y > cells[1].centroid.y > cells[2].centroid.y  # row 1 on top
    code, out, err = cli(
        "regions", "grid", "hexagonal_prism_tall", "--all-faces", "--rows", "1", "--cols", "2",
        "--catalog", tmp_catalog,
    )
    assert code == 0, err
    obj = Catalog([tmp_catalog]).load("hexagonal_prism_tall")
    for fid, face in obj.faces.items():
        mine = [obj.regions[f"f{fid}_r1c{c}"].polygon for c in (1, 2)]
        assert abs(sum(p.area for p in mine) - face.polygon.area) < 1e-10
        assert mine[0].intersection(mine[1]).area < 1e-12


def test_render_names_the_regions(cli: Cli, tmp_catalog: Path, tmp_path: Path) -> None:
    from vftwin.authoring.render import region_labels

    copy_object("square_prism", tmp_catalog, strip=True)
    assert cli("regions", "grid", "square_prism", "--face", "1", "--rows", "2",
               "--catalog", tmp_catalog)[0] == 0
    obj = Catalog([tmp_catalog]).load("square_prism")
    labels = region_labels(obj, list(obj.regions))
    assert sorted(n for n, _, _ in labels) == ["f1_r1c1", "f1_r2c1"]
    pngs = {}
    for flag in ("--names", "--no-names"):
        pngs[flag] = tmp_path / f"sq{flag}.png"
        code, out, err = cli(
            "objects", "render", "square_prism", "-o", pngs[flag], flag, "--catalog", tmp_catalog
        )
        assert code == 0, err
        assert pngs[flag].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert pngs["--names"].read_bytes() != pngs["--no-names"].read_bytes()


def test_previews_stay_unlabelled() -> None:
    """The picture written on every edit (and shipped) has no names: only `objects render`."""
    from vftwin.authoring.render import render_png
    from vftwin.authoring.store import object_mesh

    obj = SHIPPED.load("square_prism")
    shipped = (ROOT / "objects" / "square_prism" / "preview.png").read_bytes()
    assert render_png(obj, object_mesh(obj)) == shipped
    assert render_png(obj, object_mesh(obj), region_names=True) != shipped


# -- bad input -------------------------------------------------------------------------
OFF = "-0.0125,-0.0125,0.04 -0.0125,-0.0125,0.02 0.0125,-0.0185,0.02"
TINY = "-0.0125,-0.0125,0.04 -0.0125,-0.0125,0.035 -0.0105,-0.0125,0.035"


def _bad_cases(tmp_path: Path) -> dict[str, tuple[list, str]]:
    obj = SHIPPED.load("square_prism")
    scan = tmp_path / "scan.ply"
    write_scan(scan, obj, {"1": 3000}, corner_patch, (230, 40, 40), seed=1)
    small = tmp_path / "small.ply"
    write_scan(small, obj, {"1": 3000},
               lambda p: (np.abs(p[:, 0]) < 0.003) & (np.abs(p[:, 2]) < 0.004), (0, 200, 0), 2)
    garbage = tmp_path / "garbage.ply"
    garbage.write_text("not a point cloud\n")
    return {
        "off_faces": (["regions", "add", "square_prism", "x", "--points3d", OFF],
                      "point 3 (0.0125, -0.0185, 0.0200) is 6.00 mm from face"),
        "tiny_points3d": (["regions", "add", "square_prism", "x", "--points3d", TINY],
                          "smaller than a pad's footprint"),
        "no_colour": (["regions", "add", "square_prism", "x", "--from-points", scan,
                       "--color", "0,0,255"], "no point has a colour within 40 of 0,0,255"),
        "small_patch": (["regions", "add", "square_prism", "x", "--from-points", small,
                         "--color", "0,200,0"], "smaller than a pad's footprint"),
        "grid_too_fine": (["regions", "grid", "square_prism", "--face", "5", "--rows", "3",
                           "--cols", "3"], "grid does not fit face 5"),
        "grid_no_face": (["regions", "grid", "square_prism", "--face", "9"],
                         "face '9' does not exist"),
        "not_a_scan": (["regions", "add", "square_prism", "x", "--from-points", garbage],
                       "Open3D read no points from it"),
        "import_unknown_object": (["tasks", "import", PAPER, "--object", "teapot"],
                                  "teapot not in the file"),
    }


BAD = [
    "off_faces", "tiny_points3d", "no_colour", "small_patch", "grid_too_fine", "grid_no_face",
    "not_a_scan", "import_unknown_object",
]


@pytest.mark.parametrize("case", BAD)
def test_bad_input_is_one_line_exit_2_and_the_catalog_unchanged(
    case: str, cli: Cli, tmp_catalog: Path, tmp_path: Path
) -> None:
    folder = copy_object("square_prism", tmp_catalog)
    args, why = _bad_cases(tmp_path)[case]
    before = snapshot(folder)
    code, out, err = cli(*args, "--catalog", tmp_catalog)
    assert code == 2, err
    assert why in err, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("error: ")
    assert snapshot(folder) == before


def test_register_corrects_a_misplaced_scan(cli: Cli, tmp_catalog: Path, tmp_path: Path) -> None:
    """The scan is off by 2 deg and 1.8 mm: --register (ICP on all its points) puts it back."""
    import open3d as o3d

    from vftwin.model.geometry import rotation_about

    copy_object("square_prism", tmp_catalog, strip=True)
    obj = SHIPPED.load("square_prism")
    exact = tmp_path / "exact.ply"
    write_scan(exact, obj, {"1": 16000, "2": 16000, "5": 5000}, corner_patch, (230, 40, 40), 5)
    cloud = o3d.io.read_point_cloud(str(exact))
    rot, shift = rotation_about(np.array([1.0, 1.0, 1.0]), np.radians(2.0)), [1.2e-3, -8e-4, 1e-3]
    cloud.points = o3d.utility.Vector3dVector(np.asarray(cloud.points) @ rot.T + shift)
    moved = tmp_path / "moved.ply"
    o3d.io.write_point_cloud(str(moved), cloud)
    scores = {}
    for name, extra in (("raw", []), ("reg", ["--register"])):
        code, out, err = cli(
            "regions", "add", "square_prism", name, "--from-points", moved,
            "--color", "230,40,40", *extra, "--catalog", tmp_catalog,
        )
        assert code == 0, err
        regions = Catalog([tmp_catalog]).load("square_prism").regions
        scores[name] = [iou(regions[f"{name}_f{f}"].polygon, true_patch(obj, f)) for f in "15"]
    assert "registered: " in out and "pose corrected by" in out
    assert min(scores["reg"]) >= 0.95
    assert min(scores["raw"]) < 0.95  # the misplacement matters, so the test can fail


def test_a_bad_task_set_writes_nothing(cli: Cli, tmp_catalog: Path, tmp_path: Path) -> None:
    """The last task of the set cannot be grasped: no object of the set is changed."""
    doc = paper()
    names = list(doc["objects"])
    for n in names:
        copy_object(n, tmp_catalog, strip=True)
    doc["tasks"][-1]["start"]["d_left"] = 0.2  # beyond the hand's d_max
    bad = tmp_path / "tasks.json"
    bad.write_text(json.dumps(doc))
    before = snapshot(tmp_catalog)
    code, out, err = cli("tasks", "import", bad, "--catalog", tmp_catalog)
    assert code == 2, err  # found before anything is written
    last = doc["tasks"][-1]["id"]
    assert len(err.strip().splitlines()) == 1 and f"task {last}" in err and "d-left 0.2" in err
    assert snapshot(tmp_catalog) == before
    assert out == ""
