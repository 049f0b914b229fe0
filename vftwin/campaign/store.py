"""A campaign folder: its settings, the plans, and one JSON line per finished trial.

    DIR/campaign.json     settings (schema vftwin-campaign/1), written once, checked on --resume
    DIR/plans/*.json      one plan file per task (vftwin-plan/1), planned once
    DIR/trials.jsonl      one vftwin-campaign-trial/1 record per finished trial, in finishing order
    DIR/errors.jsonl      error records that --resume set aside before running them again
    DIR/rejected.jsonl    lines of trials.jsonl that are no valid record of this campaign
                          (not JSON, wrong types, a trial or task it does not have), set aside
                          by --resume; they are not counted and their trials run again
    DIR/summary.json, DIR/report.md, DIR/overlap.png, DIR/failure_rate.png   the report

Every trial line is written with one `write` on an O_APPEND descriptor and fsync'd, so a
campaign killed at any moment loses at most the trials that were running; a line torn by
the kill is cut off when the file is next opened for appending. Every line read is checked
against vftwin.schemas.campaign.CampaignTrial and the campaign's settings (its tasks, its number
of trials): `records` and `done` refuse a folder with an invalid line (InputError naming the
file and line), `set_aside_invalid` (run by --resume) moves such lines to rejected.jsonl.

A write that fails (a full disk: ENOSPC) raises OSError naming trials.jsonl, after cutting
off what it wrote of the line, so the file stays whole lines and --resume continues it.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from vftwin.errors import InputError
from vftwin.schemas.base import shown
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
REJECTED_FILE = "rejected.jsonl"  # invalid lines set aside by --resume
NOTES_MAX = 5  # invalid lines named one by one; past that, how many more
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


def brief(v: Any, limit: int = 60) -> str:
    """A value in a few words: a list as its first items and how many more, never a JSON dump
    cut mid-string."""
    if isinstance(v, list):
        items = [brief(x, 40) for x in v[:3]]
        more = f" and {len(v) - 3} more" if len(v) > 3 else ""
        return f"{len(v)}: " + ", ".join(items) + more if v else "none"
    if isinstance(v, dict):
        return "{" + ", ".join(sorted(map(str, v)))[:limit] + "}"
    text = json.dumps(v) if not isinstance(v, str) else v
    return text if len(text) <= limit else text[: limit - 3] + "..."


def conflict_text(asked: Any, on_disk: Any) -> str:
    """'asked X, on disk Y', per differing key for mappings."""
    if isinstance(asked, dict) and isinstance(on_disk, dict):
        keys = [k for k, v in asked.items() if on_disk.get(k) != v]
        return "; ".join(f"{k}: asked {brief(asked[k])}, on disk {brief(on_disk.get(k))}"
                         for k in keys[:3]) + (f"; and {len(keys) - 3} more" if len(keys) > 3
                                               else "")
    return f"asked {brief(asked)}, on disk {brief(on_disk)}"


def plan_file_name(task_id: str) -> str:
    return task_id.replace("/", "__") + ".json"


def line_problem(rec: Any, settings: dict[str, Any] | None) -> str | None:
    """Why a parsed line of trials.jsonl is no record of this campaign (None: it is one)."""
    if not isinstance(rec, dict):
        return f"expected a trial record (a JSON object), got {shown(rec)}"
    if rec.get("schema") != TRIAL_SCHEMA:
        return f"schema: expected {TRIAL_SCHEMA!r}, got {shown(rec.get('schema'))}"
    try:
        parse(CampaignTrial, rec, None)
    except InputError as e:
        return str(e)
    if settings is not None:
        tasks, n = settings.get("tasks"), settings.get("trials")
        if isinstance(tasks, list) and rec["task"] not in tasks:
            return f"task: {rec['task']!r} is not one of the campaign's {len(tasks)} tasks"
        if isinstance(n, int) and rec["trial"] >= n:
            return f"trial: {rec['trial']} is past the campaign's {n} trials (0 to {n - 1})"
    return None


def _disk_error(e: OSError, path: Path) -> OSError:
    """The OSError again, naming `path` (os.write on a descriptor names no file)."""
    return OSError(e.errno, e.strerror or os.strerror(e.errno or errno.EIO), str(path))


class CampaignStore:
    def __init__(self, root: Path | str) -> None:
        self.root = Path(root)
        self.trials_path = self.root / TRIALS_FILE
        self.settings_path = self.root / SETTINGS_FILE
        self.plans_dir = self.root / "plans"
        self._fd: int | None = None
        self.rejected: list[str] = []  # notes of the invalid lines set aside by --resume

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
                        f"({conflict_text(settings.get(k), old.get(k))}): drop that option to "
                        "finish the campaign as started, or give another --out",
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

    def scan(self) -> tuple[list[tuple[int, bytes, dict[str, Any]]], list[tuple[int, bytes, str]]]:
        """(valid lines, invalid lines) of trials.jsonl: (line number, bytes, record) and
        (line number, bytes, why). A torn last line (no newline) is in neither."""
        good: list[tuple[int, bytes, dict[str, Any]]] = []
        bad: list[tuple[int, bytes, str]] = []
        if not self.trials_path.is_file():
            return good, bad
        settings = self.read_settings()
        with self.trials_path.open("rb") as fh:
            for n, raw in enumerate(fh, 1):
                if not raw.endswith(b"\n"):
                    break  # torn last line
                try:
                    rec = json.loads(raw)
                except ValueError:  # JSONDecodeError, UnicodeDecodeError
                    bad.append((n, raw, "not a JSON line" if raw.strip() else "an empty line"))
                    continue
                why = line_problem(rec, settings)
                if why is None:
                    good.append((n, raw, rec))
                else:
                    bad.append((n, raw, why))
        return good, bad

    def set_aside_invalid(self) -> list[str]:
        """Move the invalid lines of trials.jsonl to rejected.jsonl (not counted; their trials
        run again); one note per line moved, at most NOTES_MAX and then how many more."""
        good, bad = self.scan()
        if not bad:
            return []
        with (self.root / REJECTED_FILE).open("ab") as fh:
            fh.write(b"".join(raw for _, raw, _ in bad))
            fh.flush()
            os.fsync(fh.fileno())
        atomic_write_bytes(self.trials_path, b"".join(raw for _, raw, _ in good))
        notes = [f"{self.trials_path}: line {n}: {why}; set aside in {REJECTED_FILE}, not counted"
                 for n, _, why in bad[:NOTES_MAX]]
        if len(bad) > NOTES_MAX:
            notes.append(f"{self.trials_path}: {len(bad) - NOTES_MAX} more invalid lines set "
                         f"aside in {REJECTED_FILE}")
        return notes

    def set_aside_errors(self) -> int:
        """Move error records to errors.jsonl so their trials run again; how many moved.

        A crashed trial has no outcome, so --resume treats it as missing. trials.jsonl is
        replaced atomically and keeps one line per (task, trial) pair. Invalid lines are set
        aside first (set_aside_invalid; its notes are kept in `self.rejected`).
        """
        self.rejected = self.set_aside_invalid()
        good, _ = self.scan()
        keep = [raw for _, raw, rec in good if rec.get("status") == "ok"]
        errors = [raw for _, raw, rec in good if rec.get("status") != "ok"]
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
        """The valid records in file order; InputError naming the first invalid line."""
        good, bad = self.scan()
        if bad:
            n, _, why = bad[0]
            more = f" (and {len(bad) - 1} more invalid lines)" if len(bad) > 1 else ""
            raise InputError(f"line {n}: {why}{more}; `vftwin validate --resume` sets invalid "
                             f"lines aside", str(self.trials_path))
        for _, _, rec in good:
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
        size = os.fstat(self._fd).st_size
        try:
            written = os.write(self._fd, data)
            while written < len(data):  # a short write (disk full, signal): finish the line
                written += os.write(self._fd, data[written:])
            os.fsync(self._fd)
        except OSError as e:
            try:  # no part of a line left behind (else --resume cuts it off)
                os.ftruncate(self._fd, size)
            except OSError:
                pass
            raise _disk_error(e, self.trials_path) from e

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
