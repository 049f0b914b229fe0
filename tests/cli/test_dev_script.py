"""`./dev`'s libusb check never reports an installed libusb missing (issue: SIGPIPE + pipefail)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_libusb_check_is_stable_over_300_repeats() -> None:
    out = subprocess.run(
        ["bash", str(ROOT / "tests" / "cli" / "dev_libusb_check.sh"), "300"],
        capture_output=True, text=True, timeout=300, check=True,
    ).stdout  # fmt: skip
    assert "missing" not in out
    assert "found without libusb" not in out
    assert out.strip().endswith("checked 300 times")
