"""The sweep's page and tables: every text escaped, cells linking to campaign folders."""

from __future__ import annotations

from vftwin.design.axes import Axis
from vftwin.design.report import index_html, shares, summary_markdown, table_csv


def doc() -> dict:
    def hand(v: float, feasible: int, reason: str | None) -> dict:
        hid = f"palm_width-{v:g}"
        return {"id": hid, "values": {"palm_width": v}, "hand_file": f"hands/{hid}/hand.json",
                "campaign": f"hands/{hid}/campaign", "problem": None, "feasible": feasible,
                "confirmed": 0,
                "objects": {"o<b>": {"tasks": 2, "feasible": feasible, "confirmed": 0,
                                     "mean_cost": 3.0 if feasible else None}},
                "tasks": [{"task": "o<b>/1", "status": "infeasible", "cost": None,
                           "verdict": None, "reason": reason}]}
    return {"base_hand": "ref&co", "workers": 1, "wall_time_s": 1.0,
            "settings": {"trials": 1, "tasks": ["o<b>/1", "o<b>/2"]},
            "hands": [hand(0.03, 0, "<script>alert(1)</script>"), hand(0.06, 2, None)]}


def test_every_text_is_escaped_and_cells_link_to_campaigns() -> None:
    axis = Axis("palm_width", (0.03, 0.06), (0.5, 1.0))
    page = index_html(doc(), [axis], ["plots/palm_width-feasible.png"])
    assert "<script>alert" not in page and "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    assert "o<b>" not in page and "o&lt;b&gt;" in page and "ref&amp;co" in page
    assert page.count('href="hands/palm_width-0.06/campaign/"') == 1
    assert shares(doc(), axis, "feasible") == (["o<b>"], [[0.0, 1.0]])
    assert table_csv(doc(), [axis]).splitlines()[2] == (
        "palm_width-0.06,0.06,o<b>,2,2,0,3.0,hands/palm_width-0.06/campaign")
    assert "| o<b> | 0/2 (0) | 2/2 (0) |" in summary_markdown(doc())
