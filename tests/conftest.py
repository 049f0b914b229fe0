"""Tests run without whatever external plugins happen to be installed on the machine."""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from collections.abc import Callable

os.environ["VFTWIN_PLUGINS"] = "none"


def _scratch(prefix: str) -> str:
    """A temporary folder removed when this process exits (each xdist worker has its own)."""
    path = tempfile.mkdtemp(prefix=prefix)
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


# Objects the tests create never land in the real per-user data folder.
os.environ["VFTWIN_DATA_DIR"] = _scratch("vftwin-test-data-")
os.environ["VFTWIN_CACHE_DIR"] = _scratch("vftwin-test-cache-")  # planner disk cache
os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402

from vftwin.planner import disk_cache  # noqa: E402
from vftwin.plugins import reset_registry  # noqa: E402


@pytest.fixture(autouse=True)
def _no_external_plugins(monkeypatch):
    monkeypatch.setenv("VFTWIN_PLUGINS", "none")
    reset_registry()
    yield
    reset_registry()


@pytest.fixture(autouse=True)
def _disk_cache_back_on():
    """`vftwin plan --no-cache` run in-process switches the disk cache off for the process;
    the next test (on the same xdist worker) starts with it on again."""
    yield
    disk_cache.switch_off(False)


@pytest.fixture
def cli(capsys: pytest.CaptureFixture[str]) -> Callable[..., tuple[int, str, str]]:
    """Run `vftwin ARGS` in-process through `vftwin.cli.main.main`: (exit code, stdout,
    stderr); `main` builds its click command once per process."""
    from vftwin.cli.main import main

    def run(*args: object) -> tuple[int, str, str]:
        capsys.readouterr()
        code = main([str(a) for a in args])
        out, err = capsys.readouterr()
        return code, out, err

    return run
