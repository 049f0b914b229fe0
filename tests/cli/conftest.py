"""Fixtures of the CLI tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from vftwin.model.catalog import ENV_DATA_DIR


@pytest.fixture
def data_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty per-user data folder (VFTWIN_DATA_DIR), no extra catalog."""
    d = tmp_path / "userdata"
    monkeypatch.setenv(ENV_DATA_DIR, str(d))
    monkeypatch.delenv("VFTWIN_CATALOG", raising=False)
    return d
