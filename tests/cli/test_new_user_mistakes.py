"""Issue 34: the 50 mistakes a new user makes, re-run through the real CLI
(tools/new_user_mistakes.py): none bad (no wrong exit, traceback or lost file), >= 48 clean."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.tool_loader import load_tool

TOOL = Path(__file__).resolve().parents[2] / "tools" / "new_user_mistakes.py"


@pytest.fixture(scope="module")
def tool():  # noqa: ANN201
    return load_tool("new_user_mistakes")


def test_fifty_mistakes_are_answered_cleanly(tool, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    out = tmp_path / "mistakes.json"
    rc = tool.main(["--json", str(out)])
    printed = capsys.readouterr().out
    doc = json.loads(out.read_text())
    tot = doc["totals"]
    bad = [(c["name"], c["why"], c["stderr"][:300]) for c in doc["cases"] if c["outcome"] == "bad"]
    assert tot["total"] == 50 and len({c["name"] for c in doc["cases"]}) == 50
    assert bad == [] and rc == 0, bad
    assert tot["clean"] >= 48, [(c["name"], c["why"]) for c in doc["cases"]
                                if c["outcome"] != "clean"]
    assert f"{tot['clean']} clean, {tot['unclear']} unclear, 0 bad of 50" in printed
    for c in doc["cases"]:  # every refusal left the data folder and the given files as they were
        assert c["changed"] == [] or c["outcome"] == "bad"


def test_the_classifier_can_fail(tool) -> None:  # noqa: ANN001
    case = tool.Case("x", "x", ["plan"], ("did you mean",))
    assert tool.classify(case, 0, "", "", [], None)[0] == "bad"
    assert tool.classify(case, 1, "", "error: internal error KeyError\n", [], None)[0] == "bad"
    assert tool.classify(case, 3, "", "error: did you mean 5 mm\n", [], None)[0] == "bad"
    assert tool.classify(case, 2, "", "error: did you mean 5 mm\n", ["added f"], None)[0] == "bad"
    assert tool.classify(case, 2, "", "error: no such thing\n", [], None)[0] == "unclear"
    assert tool.classify(case, 2, "", "error: a\nerror: did you mean\n", [], None)[0] == "unclear"
    assert tool.classify(case, 2, "", "error: did you mean 5 mm\n", [], None)[0] == "clean"
    warn = tool.Case("w", "w", ["simulate"], ("changed",), proceed=True, warn=True)
    assert tool.classify(warn, 0, "ok", "", [], None)[0] == "unclear"
    assert tool.classify(warn, 0, "", "warning: it changed\n", [], "lost task t")[0] == "bad"
    assert tool.classify(warn, 0, "", "warning: it changed\n", [], None)[0] == "clean"


def test_a_misspelt_key_is_named_only_when_it_is_a_near_miss() -> None:
    from vftwin.errors import InputError
    from vftwin.schemas.hand import HandFile
    from vftwin.schemas.validate import parse

    ref = json.loads((TOOL.parents[1] / "vftwin" / "data" / "hands" / "reference.json").read_text())
    typo = {**ref, "finger_lenght": ref["finger_length"]}
    del typo["finger_length"]
    with pytest.raises(InputError) as e:
        parse(HandFile, typo, "hand.json")
    assert "unknown key 'finger_lenght': did you mean 'finger_length'" in str(e.value)
    far = {**ref, "object_digest": "x"}
    del far["finger_length"]
    with pytest.raises(InputError) as e:
        parse(HandFile, far, "hand.json")
    assert "did you mean" not in str(e.value)  # two unrelated slips, each named as it is


def test_goals_on_one_face_only_are_named() -> None:
    from vftwin.authoring.edit import goal_pair_problem
    from vftwin.model.catalog import Catalog

    obj = Catalog().load("square_prism")
    on1 = [g for g, r in obj.regions.items() if r.face == "1"]
    on3 = [g for g, r in obj.regions.items() if r.face == "3"]
    assert on1 and on3
    said = goal_pair_problem(obj, on1[:1])
    assert said and "face(s) 1 only" in said and "add a goal region on face 3" in said
    assert goal_pair_problem(obj, on1[:1] + on3[:1]) is None
