"""The paper's robot results ship as the first robot trials file, with source and caveat."""

from __future__ import annotations

import json

from vftwin.robot.records import object_counts, read_records, resolve_dataset
from vftwin.schemas.robot import RobotTotals

# Table I (failure rate) and the overlap figure's caption (successful trials per object)
TABLE_I = {"square_prism": (15, 4), "rectangular_prism_curved": (10, 1),
           "rectangular_prism_large": (10, 1), "hexagonal_prism_tall": (5, 0),
           "hexagonal_prism_short": (5, 0), "rectangular_prism_small": (5, 0)}


def test_the_paper_dataset_is_table_i_with_its_source_and_caveat() -> None:
    path = resolve_dataset("paper")
    recs = read_records(path)
    assert all(isinstance(r, RobotTotals) for r in recs)
    counts = object_counts(recs)
    assert {o: (c["trials"], c["dropped"]) for o, c in counts.items()} == TABLE_I
    for r in recs:
        assert "Table I" in r.source and "not published" in r.notes
        assert r.overlap_mean == 0.70 and r.overlap_of == "all"
    paper = json.loads((path.parents[3] / "tests" / "data" / "paper_tasks.json").read_text())
    solved = {t["id"] for t in paper["tasks"] if t["reference"]["status"] == "solved"}
    assert {t for r in recs for t in r.tasks} == solved
