"""`vftwin validate --hand`: a campaign with another hand file (its plans' hand_spec is the
file's, the twin builds that hand from the plan), and a bad hand file in one line."""

from __future__ import annotations

import json

import pytest

from vftwin.design.sweep import load_base


def _hand_file(tmp_path, **values) -> str:
    spec = load_base("reference")
    spec.update(name="palm-50mm", **values)
    f = tmp_path / "palm50.json"
    f.write_text(json.dumps(spec))
    return str(f)


@pytest.mark.parametrize(
    ("hand", "words"),
    [
        ("no_such_hand", "no hand 'no_such_hand'"),
        ("{bad json", "not valid JSON"),
        ({"palm_width": -0.05}, "palm_width"),
    ],
)
def test_a_bad_hand_is_one_line_and_nothing_runs(cli, tmp_path, hand, words) -> None:
    if isinstance(hand, dict):
        hand = _hand_file(tmp_path, **hand)
    elif hand.startswith("{"):
        (tmp_path / "broken.json").write_text(hand)
        hand = str(tmp_path / "broken.json")
    out = tmp_path / "c"
    code, stdout, stderr = cli("validate", "square_prism/1", "--hand", hand, "--out", out)
    assert code == 2 and stdout == ""
    assert "--hand: " in stderr and words in stderr, stderr
    assert len(stderr.strip().splitlines()) == 1, stderr
    assert not out.exists()


def test_a_campaign_plans_and_runs_the_hand_file(cli, tmp_path) -> None:
    hand = _hand_file(tmp_path, palm_width=0.05)
    out = tmp_path / "c"
    code, _, stderr = cli(
        "validate",
        "square_prism/1",
        "--hand",
        hand,
        "--trials",
        "1",
        "--noise",
        "nominal",
        "--workers",
        "1",
        "--out",
        out,
        "--json",
    )
    assert code == 0, stderr
    settings = json.loads((out / "campaign.json").read_text())
    assert settings["planner"]["hand"] == hand  # an absolute path: workers and resume find it
    (plan_file,) = (out / "plans").glob("*.json")
    plan = json.loads(plan_file.read_text())
    assert plan["status"] == "solved"
    assert plan["hand_spec"]["name"] == "palm-50mm" and plan["hand_spec"]["palm_width"] == 0.05
    (trial,) = [json.loads(x) for x in (out / "trials.jsonl").read_text().splitlines()]
    assert trial["status"] == "ok" and trial["dropped"] is False
    # the 50 mm palm plans another way than the reference palm (the twin ran that plan)
    from vftwin.planner.api import plan as make_plan

    assert [s["primitive"] for s in plan["steps"]] != [
        s.primitive for s in make_plan("square_prism/1").steps
    ]
