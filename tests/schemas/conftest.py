"""Fixtures of the schema tests: the real CLI in-process and a catalog holding square_prism."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

SHIPPED = Path(__file__).resolve().parents[2] / "objects"



@pytest.fixture
def catalog(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A user catalog with a copy of the shipped square_prism (no preview: edits stay fast)."""
    import json

    monkeypatch.delenv("VFTWIN_CATALOG", raising=False)
    cat = tmp_path / "catalog"
    folder = cat / "square_prism"
    folder.mkdir(parents=True)
    shutil.copy(SHIPPED / "square_prism" / "mesh.obj", folder / "mesh.obj")
    spec = json.loads((SHIPPED / "square_prism" / "object.json").read_text())
    spec.pop("preview")
    (folder / "object.json").write_text(json.dumps(spec, indent=1) + "\n")
    return cat


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}
