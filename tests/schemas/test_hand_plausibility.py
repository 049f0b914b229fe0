"""Implausible hands are refused at load, in a hand file (`vftwin plan --hand FILE`) and in a
plan's embedded hand_spec (`vftwin simulate PLAN`): one line naming the file and the field,
exit 2, before any planning or simulation."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from vftwin.errors import InputError
from vftwin.model.hand import HANDS_DIR, hand_from_spec, load_hand

REFERENCE = json.loads((HANDS_DIR / "reference.json").read_text())

# (changes to the reference hand, the field the error names, words of the error)
IMPLAUSIBLE: dict[str, tuple[dict[str, Any], str, str]] = {
    "friction 100/100": ({"friction": {"high": 100.0, "low": 100.0}}, "friction.high",
                         "<= 3"),
    "friction high below low": ({"friction": {"high": 0.05, "low": 1.6}}, "friction.low",
                                "below the high one"),
    "friction high equal to low": ({"friction": {"high": 1.0, "low": 1.0}}, "friction.low",
                                   "below the high one"),
    "a 10 m palm": ({"palm_width": 10.0}, "palm_width", "<= 0.5"),
    "a 2 m finger": ({"finger_length": 2.0}, "finger_length", "<= 0.5"),
    "a pad of no height": ({"pad_height": 0.0}, "pad_height", "> 0"),
    "inverted joint limits": ({"theta_left_max": 0.77, "theta_right_min": 2.37},
                              "theta_right_min", "inverted joint limits"),
    "left finger without range": ({"theta_left_max": 0.1}, "theta_left_max", "> 0.2"),
    "d range inverted": ({"d_min": 0.12, "d_max": 0.03}, "d_max", "above d_min"),
}


def bad_hand(changes: dict[str, Any]) -> dict[str, Any]:
    h = copy.deepcopy(REFERENCE)
    h.update(copy.deepcopy(changes))
    return h


def one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and "internal" not in lines[0], err
    return lines[0]


def test_the_shipped_hands_are_plausible() -> None:
    for p in HANDS_DIR.glob("*.json"):
        load_hand(str(p))


@pytest.mark.parametrize("case", list(IMPLAUSIBLE))
def test_an_implausible_hand_spec_names_its_field(case: str) -> None:
    changes, field, words = IMPLAUSIBLE[case]
    with pytest.raises(InputError) as e:
        hand_from_spec(bad_hand(changes), "hand.json")
    msg = str(e.value)
    assert msg.startswith(f"hand.json: {field}: ") and words in msg, msg
    assert "\n" not in msg


@pytest.mark.parametrize("case", ["friction 100/100", "friction high below low", "a 10 m palm",
                                  "inverted joint limits"])
def test_plan_with_an_implausible_hand_file_exits_2(case: str, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    from vftwin.cli.main import main

    changes, field, words = IMPLAUSIBLE[case]
    hand = tmp_path / "bad_hand.json"
    hand.write_text(json.dumps(bad_hand(changes)))
    out = tmp_path / "plan.json"
    code = main(["plan", "square_prism/1", "--hand", str(hand), "-o", str(out), "--no-cache"])
    line = one_error_line(capsys)
    assert code == 2, line
    assert str(hand) in line and field in line and words in line, line
    assert not out.exists()


@pytest.mark.parametrize("case", ["friction 100/100", "friction high below low", "a 10 m palm",
                                  "inverted joint limits"])
def test_simulate_a_plan_with_an_implausible_hand_spec_exits_2(
        case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from tests.twin.handplans import make_plan
    from vftwin.cli.main import main

    changes, field, words = IMPLAUSIBLE[case]
    plan = json.loads(json.dumps(make_plan("square_prism", "1", ["slide_left_up"])))
    plan["hand_spec"] = bad_hand(changes)
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(plan))
    code = main(["simulate", str(path), "--arm", "floating"])
    line = one_error_line(capsys)
    assert code == 2, line
    assert str(path) in line and f"hand_spec.{field}" in line and words in line, line
