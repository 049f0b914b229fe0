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


# -- what ./dev does to the system (issue 34) ---------------------------------------------

FAKE_APT = """#!/bin/sh
echo "apt-get $*" >> "$APT_LOG"
if [ -n "$APT_LOCKED" ]; then
  echo "E: Could not get lock /var/lib/dpkg/lock-frontend. It is held by process 4242 (apt-get)" >&2
  exit 100
fi
exit 0
"""


@pytest.fixture
def sandbox(tmp_path: Path) -> dict[str, str]:
    """PATH with a fake apt-get (and sudo) that only log; a fake chromium pair."""
    import os

    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "apt-get").write_text(FAKE_APT)
    (bin_dir / "sudo").write_text('#!/bin/sh\n"$@"\n')
    for exe in ("chromium", "chromedriver"):
        (tmp_path / exe).write_text("#!/bin/sh\n")
    for f in [*bin_dir.iterdir(), tmp_path / "chromium", tmp_path / "chromedriver"]:
        f.chmod(0o755)
    env = {k: v for k, v in os.environ.items() if not k.startswith("VFTWIN_")}
    env.update(PATH=f"{bin_dir}:{env['PATH']}", APT_LOG=str(tmp_path / "apt.log"),
               VFTWIN_CHROMIUM=str(tmp_path / "chromium"),
               VFTWIN_CHROMEDRIVER=str(tmp_path / "chromedriver"))
    return env


def dev_functions(script: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    """Source ./dev (functions only) and run `script` in bash."""
    return subprocess.run(["bash", "-c", f'set -euo pipefail; source "{ROOT}/dev"; {script}'],
                          capture_output=True, text=True, env=env, timeout=60)


def apt_calls(env: dict[str, str]) -> list[str]:
    log = Path(env["APT_LOG"])
    return log.read_text().splitlines() if log.exists() else []


def test_nothing_is_installed_when_chromium_and_libusb_are_there(sandbox) -> None:
    r = dev_functions("has_libusb() { return 0; }; ensure_system; ensure_browser", sandbox)
    assert r.returncode == 0, r.stderr
    assert apt_calls(sandbox) == [] and r.stderr == ""


def test_it_says_what_it_installs_and_installs_only_that(sandbox) -> None:
    sandbox["VFTWIN_CHROMIUM"] = "/nonexistent/chromium"
    r = dev_functions("ensure_browser", sandbox)
    assert r.returncode == 0, r.stderr
    assert r.stderr.splitlines()[0].startswith(
        "[dev] will install with apt-get") and "chromium chromium-driver" in r.stderr
    calls = apt_calls(sandbox)
    assert calls[0] == "apt-get -o DPkg::Lock::Timeout=120 update -qq"
    assert calls[1] == ("apt-get -o DPkg::Lock::Timeout=120 install -y -qq "
                        "--no-install-recommends chromium chromium-driver")


def test_a_locked_apt_is_named_in_one_line(sandbox) -> None:
    sandbox["APT_LOCKED"] = "1"
    sandbox["VFTWIN_APT_LOCK_TIMEOUT"] = "7"
    r = dev_functions("has_libusb() { return 1; }; ensure_system", sandbox)
    assert r.returncode == 1
    lines = r.stderr.splitlines()
    assert lines[0].startswith("[dev] will install with apt-get")
    assert lines[1:] == [
        "[dev] apt is busy: could not get its lock within 7 s (Could not get lock "
        "/var/lib/dpkg/lock-frontend. It is held by process 4242 (apt-get)); rerun when the "
        "other apt is done"]
    assert apt_calls(sandbox) == ["apt-get -o DPkg::Lock::Timeout=7 update -qq"]


def test_no_system_never_touches_the_system(sandbox) -> None:
    sandbox["VFTWIN_NO_SYSTEM"] = "1"
    sandbox["VFTWIN_CHROMIUM"] = "/nonexistent/chromium"
    r = dev_functions("ensure_browser", sandbox)
    assert r.returncode == 0
    assert apt_calls(sandbox) == []
    assert r.stderr.splitlines() == [
        "[dev] missing: chromium chromium-driver (for the browser tests); VFTWIN_NO_SYSTEM=1, "
        "so not installing it: sudo apt-get install --no-install-recommends chromium "
        "chromium-driver",
        "[dev] no chromium: the browser tests will be skipped"]
    r = dev_functions("has_libusb() { return 1; }; ensure_system", sandbox)
    assert r.returncode == 1 and apt_calls(sandbox) == []
    assert len(r.stderr.splitlines()) == 1 and "missing: libusb-1.0-0" in r.stderr


def test_dev_test_with_chromium_installed_installs_nothing(sandbox) -> None:
    """The real `./dev test` (collecting one file only) with apt-get replaced by a logger."""
    venv = ROOT / ".venv"
    stamp = venv / ".vftwin-installed-dev"
    if not stamp.exists() or any((ROOT / f).stat().st_mtime > stamp.stat().st_mtime
                                 for f in ("pyproject.toml", "constraints.txt")):
        pytest.skip("./dev would (re)install the project's venv first")
    if not (Path("/usr/bin/chromium").exists() and Path("/usr/bin/chromedriver").exists()):
        pytest.skip("needs chromium installed")
    for k in ("VFTWIN_CHROMIUM", "VFTWIN_CHROMEDRIVER"):
        sandbox.pop(k)
    sandbox["VFTWIN_TEST_WORKERS"] = "0"
    r = subprocess.run([str(ROOT / "dev"), "test", "--collect-only", "-q", "-p",
                        "no:cacheprovider", "tests/cli/test_dev_script.py"],
                       capture_output=True, text=True, env=sandbox, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert apt_calls(sandbox) == []
    assert "[dev]" not in r.stderr
