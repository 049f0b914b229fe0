"""Robot trial records: the CSV and ROS 2 bag importers, bad input in one line, exit 2 and
nothing written, and the records read back as written."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.planner.helpers import run_cli
from vftwin.errors import InputError
from vftwin.robot.bag_import import import_bag, write_bag
from vftwin.robot.csv_import import import_csv
from vftwin.robot.records import object_counts, plan_sha256, read_records, write_records

STATE = {"fingers": {"left": {"face": "A", "normal_force": 2.0, "n_points": 4, "theta": 0.5,
                              "d": 0.03, "z": 0.001},
                     "right": {"face": "C", "normal_force": 1.5, "n_points": 3, "theta": 0.4}},
         "object_in_hand": {"position": [0.0, 0.05, 0.0],
                            "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}
HEADER = "task,plan,trial,outcome,drop_step,overlap_left,overlap_right,notes\n"


def _sheet(tmp_path: Path, rows: str) -> Path:
    (tmp_path / "p.json").write_text('{"a": 1}\n')
    f = tmp_path / "sheet.csv"
    f.write_text(HEADER + rows)
    return f


GOOD = ("square_prism/1,p.json,1,completed,,0.72,0.68,\n"
        "square_prism/1,p.json,2,dropped,3,,,slipped in the pivot\n"
        "hexagonal_prism_tall/2,,1,aborted,,,,operator stop\n")


def test_csv_import_round_trip(tmp_path: Path, capsys) -> None:
    f = _sheet(tmp_path, GOOD)
    out = tmp_path / "r.jsonl"
    rc, text, err = run_cli(capsys, ["robot", "import-csv", str(f), "--out", str(out)])
    assert rc == 0, err
    assert "3 trials" in text
    recs = read_records(out)
    assert [r.outcome for r in recs] == ["completed", "dropped", "aborted"]
    assert recs[0].plan.sha256 == plan_sha256(tmp_path / "p.json")
    assert recs[0].overlap.left == pytest.approx(0.72) and recs[1].drop_step == 3
    counts = object_counts(recs)
    assert counts["square_prism"]["trials"] == 2 and counts["square_prism"]["dropped"] == 1
    assert counts["square_prism"]["overlap_mean"] == pytest.approx(0.70)
    assert counts["hexagonal_prism_tall"] == {**counts["hexagonal_prism_tall"], "trials": 0,
                                              "aborted": 1}
    assert json.loads(out.read_text().splitlines()[0])["schema"] == "vftwin-robot-trials/1"


@pytest.mark.parametrize(("row", "line", "says"), [
    ("square_prism/1,p.json,1,exploded,,,,\n", 3, "outcome: expected one of completed"),
    ("square_prism/1,p.json,1,completed,,72,,\n", 3, "did you mean 72 %"),
    ("square_prism/1,p.json,1,completed,2,,,\n", 3, "drop_step is for a dropped trial"),
    ("square_prism/1,missing.json,1,completed,,,,\n", 3, "no such file 'missing.json'"),
    ("Square Prism/1,,1,completed,,,,\n", 3, "task"),
    ("square_prism/1,,x,completed,,,,\n", 3, "trial: expected an integer"),
    ("square_prism/1,,1,dropped,-1,,,\n", 3, "drop_step"),
    ("square_prism/1,,1,completed,,\n", 3, "6 cells, the header has 8"),
])
def test_a_bad_row_is_one_line_exit_2_and_nothing_written(tmp_path: Path, capsys, row: str,
                                                         line: int, says: str) -> None:
    f = _sheet(tmp_path, "square_prism/1,p.json,1,completed,,0.7,0.7,\n" + row)
    out = tmp_path / "r.jsonl"
    rc, text, err = run_cli(capsys, ["robot", "import-csv", str(f), "--out", str(out)])
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and f"{f}:{line}:" in lines[0] and says in lines[0], err
    assert not out.exists() and not list(tmp_path.glob(".r.jsonl*"))


def test_a_bad_header_names_line_1(tmp_path: Path) -> None:
    f = tmp_path / "s.csv"
    f.write_text("task,result\nsquare_prism/1,ok\n")
    with pytest.raises(InputError, match=r"s.csv:1: unknown column 'result'"):
        import_csv(f)


def test_an_existing_file_is_kept_when_the_import_fails(tmp_path: Path, capsys) -> None:
    out = tmp_path / "r.jsonl"
    out.write_text("old\n")
    f = _sheet(tmp_path, "square_prism/1,,1,maybe,,,,\n")
    rc, _, _ = run_cli(capsys, ["robot", "import-csv", str(f), "--out", str(out)])
    assert rc == 2 and out.read_text() == "old\n"


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_bag_import_reads_back_what_a_real_bag_holds(tmp_path: Path, capsys, storage) -> None:
    bag = tmp_path / "trial1"
    moved = json.loads(json.dumps(STATE))
    moved["fingers"]["left"]["d"] = 0.035
    write_bag(bag, [STATE, moved], {"outcome": "dropped", "drop_step": 2}, storage=storage)
    out = tmp_path / "r.jsonl"
    rc, text, err = run_cli(capsys, ["robot", "import-bag", str(bag), "--task", "square_prism/1",
                                     "--out", str(out)])
    assert rc == 0, err
    assert "2 measured steps" in text
    (rec,) = read_records(out)
    assert rec.outcome == "dropped" and rec.drop_step == 2
    assert [s.fingers.left.d for s in rec.steps] == [0.03, 0.035]
    assert rec.steps[0].fingers.right.face == "C"


def test_bag_import_bad_message_and_disagreement(tmp_path: Path, capsys) -> None:
    bad = json.loads(json.dumps(STATE))
    bad["fingers"]["left"]["normal_force"] = -1.0
    bag = tmp_path / "b"
    write_bag(bag, [STATE, bad], None)
    with pytest.raises(InputError, match=r"/vftwin/measured_state\[1\]: fingers.left.normal_force"):
        import_bag(bag, "square_prism/1", outcome="completed")
    bag2 = tmp_path / "b2"
    write_bag(bag2, [STATE], {"outcome": "completed"})
    out = tmp_path / "r.jsonl"
    rc, _, err = run_cli(capsys, ["robot", "import-bag", str(bag2), "--task", "square_prism/1",
                                  "--outcome", "dropped", "--out", str(out)])
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "says completed" in err
    assert not out.exists()
    bag3 = tmp_path / "b3"
    write_bag(bag3, [STATE], None)
    with pytest.raises(InputError, match="no outcome"):
        import_bag(bag3, "square_prism/1")  # neither the bag nor the caller says
    with pytest.raises(InputError, match="not a readable ROS 2 bag|no such bag"):
        import_bag(tmp_path / "nothing", "square_prism/1", outcome="completed")


def test_a_bad_jsonl_line_names_file_and_line(tmp_path: Path) -> None:
    recs = import_csv(_sheet(tmp_path, GOOD))
    out = tmp_path / "r.jsonl"
    write_records(out, recs)
    lines = out.read_text().splitlines()
    lines[1] = lines[1].replace('"dropped"', '"lost"')
    out.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=r"r.jsonl:2: outcome"):
        read_records(out)
