"""Shared helpers of the tests that use the real planner and twin."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
# Two tasks the planner solves in well under a second (short twin trials, too).
# short/3 has no plan in the physics model at pad friction 1.0 (roll_friction): short/2 instead
SMALL_TASKS = ["hexagonal_prism_short/2", "hexagonal_prism_tall/2"]
VOLATILE = ("wall_time_s",)  # the only fields allowed to differ between equal trials


def require_real_stack() -> None:
    """Skip unless the real planner and twin are importable."""
    pytest.importorskip("vftwin.planner.api", reason="the planner has not landed")
    pytest.importorskip("vftwin.twin.trial", reason="the twin has not landed")


def cli(*args: str, timeout: float = 900, **popen: Any) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, "-m", "vftwin.cli.main", *args],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout, **popen,
    )  # fmt: skip


def cli_popen(*args: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    return subprocess.Popen(
        [sys.executable, "-m", "vftwin.cli.main", *args],
        cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        start_new_session=True,
    )  # fmt: skip


def trial_lines(out: Path, complete_only: bool = False) -> list[dict[str, Any]]:
    """The records of trials.jsonl; `complete_only` skips a line torn by a kill."""
    raw = (out / "trials.jsonl").read_bytes()
    if complete_only:
        raw = raw[: raw.rfind(b"\n") + 1]
    return [json.loads(x) for x in raw.splitlines()]


def stable(rec: dict[str, Any]) -> dict[str, Any]:
    """A trial record without the fields that legitimately vary between equal runs."""
    return {k: v for k, v in rec.items() if k not in VOLATILE}


def by_pair(recs: list[dict[str, Any]]) -> dict[tuple[str, int], dict[str, Any]]:
    return {(r["task"], r["trial"]): stable(r) for r in recs}


def simulate(out: Path, task: str) -> dict[str, Any]:
    """`vftwin simulate PLAN --json` of the plan a campaign in `out` made for `task`.

    A failed simulation gives {"error": its last stderr line}.
    """
    plan = out / "plans" / (task.replace("/", "__") + ".json")
    r = cli("simulate", str(plan), "--json", timeout=600)
    if r.returncode != 0:
        return {"error": r.stderr.strip().splitlines()[-1]}
    return json.loads(r.stdout)


def same_outcome(rec: dict[str, Any], plain: dict[str, Any]) -> bool:
    """A campaign trial and a plain simulation agree: same drop and overlaps, or both failed
    with the same exception."""
    if "error" in plain:
        exc = plain["error"].removeprefix("error: internal error ").split(":")[0]
        return rec["status"] == "error" and rec["error"].startswith(exc)
    return rec["status"] == "ok" and (rec["dropped"], rec["overlap"]) == (
        plain["dropped"], plain["final"]["overlap"],
    )  # fmt: skip
