"""Tests run without whatever external plugins happen to be installed on the machine."""

from __future__ import annotations

import os
import tempfile

os.environ["VFTWIN_PLUGINS"] = "none"
# Objects the tests create never land in the real per-user data folder.
os.environ["VFTWIN_DATA_DIR"] = tempfile.mkdtemp(prefix="vftwin-test-data-")
os.environ["VFTWIN_CACHE_DIR"] = tempfile.mkdtemp(prefix="vftwin-test-cache-")  # planner disk cache
os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402

from vftwin.plugins import reset_registry  # noqa: E402


@pytest.fixture(autouse=True)
def _no_external_plugins(monkeypatch):
    monkeypatch.setenv("VFTWIN_PLUGINS", "none")
    reset_registry()
    yield
    reset_registry()
