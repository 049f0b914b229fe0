"""Reading and writing robot trial files (vftwin-robot-trials/1, JSON Lines).

Every line is validated on reading; a bad line is an InputError naming `file:line` and what
is wrong. Writing is atomic: the whole file or nothing.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from vftwin.errors import InputError
from vftwin.schemas.base import shown
from vftwin.schemas.robot import ROBOT_TRIALS_SCHEMA, RobotTotals, RobotTrial
from vftwin.schemas.validate import first_error
from vftwin.storage import atomic_write_text, parse_json_text, read_bytes_limited

Record = RobotTrial | RobotTotals


def shipped_robot_dir() -> Path:
    return Path(__file__).resolve().parents[1] / "data" / "robot"


def resolve_dataset(name_or_path: str | Path) -> Path:
    """A robot trials file by path, or a shipped dataset by name (`paper`)."""
    p = Path(name_or_path)
    if p.exists() or p.suffix or len(p.parts) > 1:
        if not p.is_file():
            raise InputError("no such robot trials file", str(p))
        return p
    f = shipped_robot_dir() / f"{p}.jsonl"
    if not f.is_file():
        known = sorted(x.stem for x in shipped_robot_dir().glob("*.jsonl"))
        raise InputError(f"no robot trials file {str(p)!r} and no shipped dataset of that name "
                         f"(shipped: {', '.join(known)})")
    return f


def plan_sha256(path: Path | str) -> str:
    """The content hash a record uses for a plan: SHA-256 of the file's bytes."""
    return hashlib.sha256(read_bytes_limited(path, "plan file")).hexdigest()


def parse_record(doc: Any, where: str) -> Record:
    """One line's document as a typed record; InputError `where: what` otherwise."""
    from pydantic import ValidationError

    # the kind picks the record type here, so an error's path is the line's own keys
    kinds: dict[str, type[Record]] = {"trial": RobotTrial, "totals": RobotTotals}
    if not isinstance(doc, dict):
        raise InputError("expected an object (mapping)", where)
    if doc.get("kind") not in kinds:
        raise InputError(f"kind: expected 'trial' or 'totals', got {shown(doc.get('kind'))}",
                         where)
    try:
        return kinds[doc["kind"]].model_validate(doc)
    except ValidationError as e:
        raise InputError(first_error(e, doc), where) from None


def read_records(path: Path | str) -> list[Record]:
    """Every record of a robot trials file (blank lines skipped)."""
    path = Path(path)
    text = read_bytes_limited(path, "robot trials file").decode("utf-8", errors="replace")
    out: list[Record] = []
    for i, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        where = f"{path}:{i}"
        try:
            doc = parse_json_text(line)
        except (ValueError, InputError) as e:
            raise InputError(f"not a JSON line ({str(e).splitlines()[0]})", where) from None
        out.append(parse_record(doc, where))
    if not out:
        raise InputError("no records", str(path))
    return out


def record_json(rec: Record) -> dict[str, Any]:
    return rec.model_dump(mode="json", by_alias=True, exclude_none=True)


def write_records(path: Path | str, records: Iterable[Record]) -> int:
    """Write the records as JSON Lines, atomically; returns how many."""
    lines = [json.dumps(record_json(r), separators=(",", ":")) for r in records]
    atomic_write_text(path, "".join(line + "\n" for line in lines))
    return len(lines)


def trial_record(**fields: Any) -> RobotTrial:
    """A trial record from its fields (validated, InputError on a bad value)."""
    doc = {"schema": ROBOT_TRIALS_SCHEMA, "kind": "trial", **fields}
    rec = parse_record(doc, fields.get("task") or "trial")
    assert isinstance(rec, RobotTrial)
    return rec


def object_counts(records: Sequence[Record]) -> dict[str, dict[str, Any]]:
    """Per object: trials, drops, aborted, held overlaps, tasks (None: any of the object's) and
    the per-task counts of the trial records. Aborted trials are neither drops nor held: they
    count in `aborted` only, not in the binomial `trials`."""
    out: dict[str, dict[str, Any]] = {}

    def row(obj: str) -> dict[str, Any]:
        return out.setdefault(obj, {"trials": 0, "dropped": 0, "aborted": 0, "overlaps": [],
                                    "overlap_mean": None, "overlap_of": "object",
                                    "by_task": {}, "tasks": set(), "any_task": False,
                                    "plan_trials": None})

    for r in records:
        if isinstance(r, RobotTotals):
            o = row(r.object)
            o["trials"] += r.trials - r.aborted
            o["dropped"] += r.dropped
            o["aborted"] += r.aborted
            if r.plan_trials is not None:
                o["plan_trials"] = r.plan_trials
            if r.overlap_mean is not None:
                o["overlap_mean"], o["overlap_of"] = r.overlap_mean, r.overlap_of
            if r.tasks:
                o["tasks"].update(r.tasks)
            else:
                o["any_task"] = True
        else:
            o = row(r.object_name)
            o["tasks"].add(r.task)
            if r.outcome == "aborted":
                o["aborted"] += 1
                continue
            t = o["by_task"].setdefault(r.task, {"trials": 0, "dropped": 0})
            t["trials"] += 1
            o["trials"] += 1
            if r.outcome == "dropped":
                t["dropped"] += 1
                o["dropped"] += 1
            elif r.overlap is not None:
                vals = [v for v in (r.overlap.left, r.overlap.right) if v is not None]
                if vals:
                    o["overlaps"].append(sum(vals) / len(vals))
    for o in out.values():
        if o["overlaps"] and o["overlap_mean"] is None:
            o["overlap_mean"] = sum(o["overlaps"]) / len(o["overlaps"])
        o["tasks"] = None if o["any_task"] else sorted(o["tasks"])
        del o["any_task"]
    return out
