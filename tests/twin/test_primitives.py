"""One test per primitive on the square prism from its nominal start grasp (floating hand).

Slides and moves: the measured change of d (or z) matches the commanded 5 mm step within 1 mm.
Rotations and pivots (from the planner's square_prism/1 plan): the pads land on the predicted
faces and the object's orientation in the hand is within 3 degrees of the prediction.
"""

from __future__ import annotations

import pytest

from tests.twin.handplans import make_plan
from vftwin.twin.trial import run_trial

STEP = 0.005


def _delta(res: dict, key: str, side: str) -> float:
    before = res["start"]["measured"]["fingers"][side][key]
    after = res["steps"][-1]["measured"]["fingers"][side][key]
    return after - before


@pytest.mark.parametrize(
    "prim,key,side,sign",
    [
        ("slide_left_up", "d", "left", +1),
        ("slide_left_down", "d", "left", -1),
        ("slide_right_up", "d", "right", +1),
        ("slide_right_down", "d", "right", -1),
        ("move_up", "z", "left", +1),
        ("move_down", "z", "left", -1),
    ],
)
def test_slide_and_move_step_within_1mm(prim: str, key: str, side: str, sign: int) -> None:
    task = "2" if prim == "move_down" else "1"  # task 2 starts at z = 2 cm: room to move down
    obj = "square_prism"
    res = run_trial(make_plan(obj, task, [prim]), arm="floating")
    assert not res["dropped"]
    step = res["steps"][-1]
    assert step["face_match"]
    moved = _delta(res, key, side)
    assert abs(moved - sign * STEP) < 1e-3, (prim, moved)
    other = "right" if side == "left" else "left"
    if key == "d":  # the high-friction finger keeps its contact
        assert abs(_delta(res, "d", other)) < 1e-3


@pytest.mark.slow
def test_rotation_and_pivot_land_on_predicted_faces(planned) -> None:
    plan = planned("square_prism/1")
    res = run_trial(plan, arm="floating")
    assert not res["dropped"]
    for s in res["steps"]:
        if s["primitive"].startswith("rotate") or s["primitive"] == "pivot":
            assert s["face_match"], s["primitive"]
            assert s["rotation_error_deg"] < 3.0, (s["primitive"], s["rotation_error_deg"])
    assert any(s["primitive"] == "pivot" for s in res["steps"])
