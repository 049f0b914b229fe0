"""Objects nobody tuned for, authored in the test session into a temporary catalog."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vftwin.planner import bench_objects as bo
from vftwin.storage import atomic_write_text

# issue 14's objects: an octagonal prism (side 12 mm, height 70 mm), a 30 x 40 x 60 mm box
# from a noisy scan (faces tilted ~0.1 degrees) and the exact box of the same size
OFF_LATTICE_D = 0.0937  # m: a start no 5 mm lattice counted from an edge contains


def _write(catalog: Path, spec: dict) -> None:
    folder = catalog / spec["name"]
    folder.mkdir(parents=True)
    atomic_write_text(folder / "object.json", json.dumps(spec, indent=1) + "\n")


def _with_tasks(spec: dict) -> dict:
    # "full": goals the whole neighbouring faces; "upper": their upper parts (the pads,
    # 35 mm or less above the table, cannot move there: infeasible); "offgrid": full faces
    # from an off-lattice start; "high": goals on the upper parts, pads high enough to move
    # there; "low": goals on the lower parts, one move down; "mid": one move up; "around": a
    # start from which five ccw rotations (with slides between) are feasible
    spec = bo.neighbour_task(spec, "high", z=0.0153, t_lim=(0.005, 1.0))
    spec = bo.neighbour_task(spec, "low", z=0.0153, t_lim=(-1.0, 0.026))
    spec = bo.neighbour_task(spec, "mid", z=0.01, t_lim=(0.0, 1.0))
    spec = bo.neighbour_task(spec, "around", d=(0.0401, 0.0605))
    spec = bo.neighbour_task(spec, "full")
    spec = bo.neighbour_task(spec, "upper", t_lim=(0.0, 1.0))
    return bo.neighbour_task(spec, "offgrid", d=OFF_LATTICE_D)


@pytest.fixture(scope="session")
def untuned_catalog(tmp_path_factory) -> Path:
    cat = tmp_path_factory.mktemp("untuned_catalog")
    for spec in (
        bo.octagonal_prism_spec("octagon"),
        bo.scanned_box_spec("scanned_box"),
        bo.box_spec("exact_box", 0.03, 0.04, 0.06),
    ):
        _write(cat, _with_tasks(spec))
    return cat


@pytest.fixture(autouse=True)
def _empty_disk_cache(tmp_path_factory, monkeypatch):
    """Each planner test starts with an empty disk cache of its own (what it reuses is
    what it built itself)."""
    from vftwin.planner import reuse

    reuse.flush()  # what earlier tests built goes to their folders, not this one
    monkeypatch.setenv("VFTWIN_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    yield
    reuse.flush()
