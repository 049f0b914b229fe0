"""A campaign folder: its settings, the plans, and one JSON line per finished trial.

    DIR/campaign.json     settings (schema vftwin-campaign/1), written once, checked on --resume
    DIR/plans/*.json      one plan file per task (vftwin-plan/1), planned once
    DIR/trials.jsonl      one vftwin-campaign-trial/1 record per finished trial, in finishing order
    DIR/errors.jsonl      error records that --resume set aside before running them again
    DIR/summary.json, DIR/report.md, DIR/overlap.png, DIR/failure_rate.png   the report

Every trial line is written with one `write` on an O_APPEND descriptor and fsync'd, so a
campaign killed at any moment loses at most the trials that were running; a line torn by
the kill is cut off when the file is next opened for appending.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from vftwin.errors import InputError
from vftwin.schemas.campaign import CAMPAIGN_SCHEMA, TRIAL_SCHEMA, CampaignSettings, CampaignTrial
from vftwin.schemas.validate import parse
from vftwin.storage import (
    atomic_write_bytes,
    atomic_write_json,
    parse_json_text,
    read_bytes_limited,
    read_json,
)

TRIALS_FILE = "trials.jsonl"
ERRORS_FILE = "errors.jsonl"  # error records set aside by --resume
SETTINGS_FILE = "campaign.json"
# Settings that must agree for --resume to continue a campaign rather than mix two.
RESUME_KEYS = ("seed", "trials", "tasks", "noise", "arm", "planner", "loop")


def _conflicts(asked: Any, on_disk: Any) -> bool:
    """A setting asked for on --resume that differs from the one on disk (None: not asked)."""
    if asked is None:
        return False
    if isinstance(asked, dict) and isinstance(on_disk, dict):
        return any(on_disk.get(k) != v for k, v in asked.items())
    return bool(asked != on_disk)


def plan_file_name(task_id: str) -> str:
    return task_id.replace("/", "__") + ".json"


class CampaignStore:
    def __init__(self, root: Path | str) -> None:
        self.root = Path(root)
        self.trials_path = self.root / TRIALS_FILE
        self.settings_path = self.root / SETTINGS_FILE
        self.plans_dir = self.root / "plans"
        self._fd: int | None = None

    # -- settings ------------------------------------------------------------------------
    def read_settings(self) -> dict[str, Any] | None:
        """campaign.json, validated against vftwin.schemas.campaign (None: not started)."""
        if not self.settings_path.is_file():
            return None
        d = read_json(self.settings_path, "campaign settings")
        if not isinstance(d, dict) or d.get("schema") != CAMPAIGN_SCHEMA:
            got = d.get("schema") if isinstance(d, dict) else type(d).__name__
            raise InputError(f"not a campaign folder (schema {got!r})", str(self.root))
        parse(CampaignSettings, d, str(self.settings_path))
        return d

    def start(self, settings: dict[str, Any], resume: bool) -> dict[str, Any]:
        """Create or reopen the folder; returns the settings in force.

        Without `resume` the folder must not hold trials already; with it, the settings on
        disk win and must match `settings` where both define them.
        """
        old = self.read_settings()
        if old is not None and not resume and self.has_trials():
            raise InputError(
                "holds a campaign already: pass --resume to finish it, or another --out",
                str(self.root),
            )
        if old is not None and resume:
            for k in RESUME_KEYS:
                if _conflicts(settings.get(k), old.get(k)):
                    raise InputError(
                        f"--resume with a different {k!r} than the campaign was started with "
                        f"(on disk: {json.dumps(old.get(k))[:200]})",
                        str(self.root),
                    )
            return old
        settings = {"schema": CAMPAIGN_SCHEMA, **settings}
        if old is not None:  # started before but no trial finished: start over, plans too
            shutil.rmtree(self.plans_dir, ignore_errors=True)
        self.root.mkdir(parents=True, exist_ok=True)
        atomic_write_json(self.settings_path, settings)
        return settings

    # -- plans ---------------------------------------------------------------------------
    def plan_path(self, task_id: str) -> Path:
        return self.plans_dir / plan_file_name(task_id)

    def load_plan(self, task_id: str) -> dict[str, Any] | None:
        p = self.plan_path(task_id)
        if not p.is_file():
            return None
        try:
            return parse_json_text(read_bytes_limited(p, "plan"))
        except ValueError:  # also JSONDecodeError, UnicodeDecodeError
            return None  # torn by a kill before the rename? planned again

    def save_plan(self, task_id: str, plan: dict[str, Any]) -> None:
        atomic_write_json(self.plan_path(task_id), plan)

    # -- trials --------------------------------------------------------------------------
    def has_trials(self) -> bool:
        return self.trials_path.is_file() and self.trials_path.stat().st_size > 0

    def records(self) -> list[dict[str, Any]]:
        """Every complete trial record, first one of each (task, trial) pair only."""
        seen: set[tuple[str, int]] = set()
        out = []
        for rec in self._iter_lines():
            k = (rec["task"], rec["trial"])
            if k not in seen:
                seen.add(k)
                out.append(rec)
        return out

    def done(self) -> set[tuple[str, int]]:
        return {(r["task"], r["trial"]) for r in self._iter_lines()}

    def set_aside_errors(self) -> int:
        """Move error records to errors.jsonl so their trials run again; how many moved.

        A crashed trial has no outcome, so --resume treats it as missing. trials.jsonl is
        replaced atomically and keeps one line per (task, trial) pair.
        """
        if not self.has_trials():
            return 0
        keep, errors = [], []
        with self.trials_path.open("rb") as fh:
            for raw in fh:
                try:
                    rec = json.loads(raw)
                except json.JSONDecodeError:
                    continue  # torn line
                (errors if rec.get("status") != "ok" else keep).append(raw)
        if not errors:
            return 0
        with (self.root / ERRORS_FILE).open("ab") as fh:
            fh.write(b"".join(errors))
            fh.flush()
            os.fsync(fh.fileno())
        atomic_write_bytes(self.trials_path, b"".join(keep))
        return len(errors)

    @contextmanager
    def locked(self) -> Iterator[None]:
        """Hold DIR/.lock: one campaign process per folder at a time."""
        self.root.mkdir(parents=True, exist_ok=True)
        with (self.root / ".lock").open("w") as fh:
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise InputError(
                    "another `vftwin validate` is running on this folder", str(self.root)
                ) from None
            yield

    def _iter_lines(self) -> Iterator[dict[str, Any]]:
        if not self.trials_path.is_file():
            return
        with self.trials_path.open("rb") as fh:
            for n, raw in enumerate(fh, 1):
                if not raw.endswith(b"\n"):
                    return  # torn last line
                try:
                    rec = json.loads(raw)
                except ValueError:  # JSONDecodeError, UnicodeDecodeError
                    continue
                if isinstance(rec, dict) and rec.get("schema") == TRIAL_SCHEMA:
                    parse(CampaignTrial, rec, f"{self.trials_path}: line {n}")
                    yield rec

    def open_for_append(self) -> None:
        self.root.mkdir(parents=True, exist_ok=True)
        self._repair_tail()
        self._fd = os.open(self.trials_path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)

    def _repair_tail(self) -> None:
        """Cut a line torn by a kill, so the next record starts on a line of its own."""
        if not self.has_trials():
            return
        with self.trials_path.open("rb+") as fh:
            data = fh.read()
            if data.endswith(b"\n"):
                return
            fh.truncate(data.rfind(b"\n") + 1)
            fh.flush()
            os.fsync(fh.fileno())

    def append(self, record: dict[str, Any]) -> None:
        if self._fd is None:
            self.open_for_append()
        assert self._fd is not None
        line = json.dumps({"schema": TRIAL_SCHEMA, **record}, separators=(",", ":")) + "\n"
        data = line.encode()
        written = os.write(self._fd, data)
        while written < len(data):  # a short write (disk full, signal): finish the line
            written += os.write(self._fd, data[written:])
        os.fsync(self._fd)

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
