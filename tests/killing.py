"""Killing a run part-way, as a user's Ctrl-C or a crash would (the resume tests)."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path


def kill_at_lines(proc: subprocess.Popen, lines: Path, n: int, what: str) -> None:
    """SIGKILL the process group of `proc` (started with start_new_session) once the file
    `lines` has `n` lines; `what` (the run) must not end before that, within 60 s."""
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if lines.is_file() and len(lines.read_bytes().splitlines()) >= n:
            break
        assert proc.poll() is None, f"{what} ended before it could be killed"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
