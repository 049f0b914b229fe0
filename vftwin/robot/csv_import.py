"""A lab's trial sheet (CSV) as robot trial records.

The first line names the columns; `task` and `outcome` are required, the rest optional:

    task,plan,trial,outcome,drop_step,overlap_left,overlap_right,notes
    square_prism/1,plans/square_prism__1.json,1,completed,,0.72,0.68,
    square_prism/1,plans/square_prism__1.json,2,dropped,3,,,slipped in the pivot

`plan` is a plan file (relative to the CSV's folder, hashed on import so the record names its
content) or the file's SHA-256; `outcome` is completed, dropped or aborted; `drop_step` the
step it dropped at (1 = first, 0 = while grasping); overlaps are fractions (0.72, not 72).
An empty cell is "not recorded". Any bad cell is an InputError naming `file:line`, column and
what was expected, and nothing is written.
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path
from typing import Any

from vftwin.errors import InputError
from vftwin.robot.records import parse_record, plan_sha256
from vftwin.schemas.robot import OUTCOMES, ROBOT_TRIALS_SCHEMA, SHA256_PATTERN, RobotTrial
from vftwin.storage import read_bytes_limited

COLUMNS = ("task", "object", "plan", "trial", "outcome", "drop_step", "overlap_left",
           "overlap_right", "notes")
REQUIRED = ("task", "outcome")
_SHA = re.compile(SHA256_PATTERN)


def _int(v: str, col: str) -> int:
    try:
        return int(v)
    except ValueError:
        raise ValueError(f"{col}: expected an integer, got {v!r}") from None


def _fraction(v: str, col: str) -> float:
    try:
        x = float(v.rstrip("%")) / (100 if v.endswith("%") else 1)
    except ValueError:
        raise ValueError(f"{col}: expected a fraction in [0, 1], got {v!r}") from None
    if not 0 <= x <= 1:
        hint = f"; did you mean {x:g} %? write {x / 100:g}" if 1 < x <= 100 else ""
        raise ValueError(f"{col}: expected a fraction in [0, 1], got {v!r}{hint}")
    return x


def _row_doc(row: dict[str, str], base: Path) -> dict[str, Any]:
    doc: dict[str, Any] = {"schema": ROBOT_TRIALS_SCHEMA, "kind": "trial"}
    for col in REQUIRED:
        if not row.get(col):
            raise ValueError(f"{col}: missing (the column is required)")
    outcome = row["outcome"].strip().lower()
    if outcome not in OUTCOMES:
        raise ValueError(f"outcome: expected one of {', '.join(OUTCOMES)}, got {row['outcome']!r}")
    doc.update(task=row["task"], outcome=outcome)
    if row.get("object"):
        doc["object"] = row["object"]
    if row.get("plan"):
        p = row["plan"]
        if _SHA.match(p):
            doc["plan"] = {"sha256": p}
        else:
            f = Path(p) if Path(p).is_absolute() else base / p
            if not f.is_file():
                raise ValueError(f"plan: no such file {p!r} (relative to {base})")
            doc["plan"] = {"file": p, "sha256": plan_sha256(f)}
    if row.get("trial"):
        doc["trial"] = _int(row["trial"], "trial")
    if row.get("drop_step"):
        doc["drop_step"] = _int(row["drop_step"], "drop_step")
    ov = {s: _fraction(row[f"overlap_{s}"], f"overlap_{s}") for s in ("left", "right")
          if row.get(f"overlap_{s}")}
    if ov:
        doc["overlap"] = ov
    if row.get("notes"):
        doc["notes"] = row["notes"]
    return doc


def import_csv(path: Path | str) -> list[RobotTrial]:
    """Every row of the sheet as a trial record; InputError at the first bad row."""
    path = Path(path)
    text = read_bytes_limited(path, "CSV file").decode("utf-8-sig", errors="replace")
    reader = csv.reader(io.StringIO(text))
    try:
        header = [h.strip().lower() for h in next(reader)]
    except StopIteration:
        raise InputError("empty file (expected a header line naming the columns)",
                         f"{path}:1") from None
    unknown = [h for h in header if h not in COLUMNS]
    if unknown:
        raise InputError(f"unknown column {unknown[0]!r} (known: {', '.join(COLUMNS)})",
                         f"{path}:1")
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise InputError(f"missing column {missing[0]!r}", f"{path}:1")
    if len(set(header)) != len(header):
        raise InputError("a column is named twice", f"{path}:1")
    out: list[RobotTrial] = []
    for cells in reader:
        line = reader.line_num
        if not any(c.strip() for c in cells):
            continue
        where = f"{path}:{line}"
        if len(cells) != len(header):
            raise InputError(f"{len(cells)} cells, the header has {len(header)}", where)
        row = {h: c.strip() for h, c in zip(header, cells, strict=True)}
        try:
            doc = _row_doc(row, path.parent)
        except ValueError as e:
            raise InputError(str(e), where) from None
        rec = parse_record(doc, where)
        assert isinstance(rec, RobotTrial)
        out.append(rec)
    if not out:
        raise InputError("no trial rows after the header", str(path))
    return out
