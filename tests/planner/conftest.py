"""Objects nobody tuned for, authored in the test session into a temporary catalog."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vftwin.planner import bench_objects as bo
from vftwin.storage import atomic_write_text


def _write(catalog: Path, spec: dict) -> None:
    folder = catalog / spec["name"]
    folder.mkdir(parents=True)
    atomic_write_text(folder / "object.json", json.dumps(spec, indent=1) + "\n")

@pytest.fixture(scope="session")
def untuned_catalog(tmp_path_factory) -> Path:
    cat = tmp_path_factory.mktemp("untuned_catalog")
    for spec in bo.untuned_specs()[:3]:  # the octagon, the scanned box, the exact box
        _write(cat, spec)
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
