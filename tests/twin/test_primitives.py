"""One test per primitive on paper objects from their nominal start grasps.

Slides and moves (square prism, floating hand and Panda): the measured change of d (or z)
matches the commanded 5 mm step within 1 mm. Rotations and pivots (the planner's plans, on the
Panda): the pads land on the predicted faces and the object's orientation in the hand is within
3 degrees of the model's; where physics disagrees with the plan the measured behaviour is
pinned.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from tests.twin.handplans import make_plan, uncalibrated_params
from vftwin.twin.plan_check import check_plan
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
@pytest.mark.parametrize("arm", ["floating", "panda"])
def test_slide_and_move_step_within_1mm(prim: str, key: str, side: str, sign: int,
                                        arm: str) -> None:
    task = "2" if prim == "move_down" else "1"  # task 2 starts at z = 2 cm: room to move down
    obj = "square_prism"
    res = run_trial(check_plan(make_plan(obj, task, [prim])), arm=arm)
    assert not res["dropped"]
    step = res["steps"][-1]
    assert step["face_match"]
    moved = _delta(res, key, side)
    assert abs(moved - sign * STEP) < 1e-3, (prim, moved)
    other = "right" if side == "left" else "left"
    if key == "d":  # the high-friction finger keeps its contact
        assert abs(_delta(res, "d", other)) < 1e-3


# Rotations and pivots from the planner's plans, on the Panda: the steps land on the predicted
# faces and the object's orientation in the hand is within 3 degrees of the model's (the object
# flat on the pad the model has it on). Where the measured error is above 3 degrees it is
# pinned here, above the worst of 6 runs (nominal and five 10 um grasp offsets,
# tools/twin_robustness.py's variants), with the calibrated hand (the default twin parameters).
# The rubber pads (800 N/m) let the object sink up to ~3 mm into them, most on the torque pad,
# which touches the object's corner (as the model's closed chain says).
# * curved/2: the plan ends the roll 2.5 deg inside the left finger's limit; the sunk,
#   rounded-edged prism ends up to 7 deg off (10 before the rotate executor rolled rounded
#   edges, docs/rotation_twin.md).
# * the mesh objects on slabs (`object_slab`, 2026-12-22): the hexagons' rotations land within
#   1.6 deg (4.2 and 5.0 on one hull), the curved prism's rotate_cw up to 9.6 (7.0 on one hull).
LANDING = [
    ("hexagonal_prism_short/2", {}),  # rotate_cw onto the end faces: worst 1.5
    ("hexagonal_prism_tall/4", {}),  # moves, slides, pivot: worst 1.2
    ("hexagonal_prism_tall/2", {}),  # after three move_down: worst 1.6
    ("square_prism/1", {"rotate_ccw": 5.0, "pivot": 5.0}),  # 4.2; slides, pivot 4.1
    ("square_prism/4", {}),  # moves, slides, pivot: worst 0.9
    ("rectangular_prism_curved/2", {"rotate_cw": 10.5}),  # worst 9.6, see above
    ("rectangular_prism_curved/4", {}),  # moves and slides, pivot: worst 1.6
]
# worst measured: +3.2 (square_prism/3), +2.7 (square_prism/1): the pivot's final slide onto
# the after-state's grasp (docs/pivot_twin.md) turns the object a little on the table
PIVOT_ADDS_DEG = 3.5
EXPECTED_EVENTS: dict[str, str] = {}


@pytest.mark.slow
@pytest.mark.parametrize("task,pinned", LANDING)
def test_rotation_and_pivot_land_on_predicted_faces(planned, task: str, pinned: dict) -> None:
    plan = planned(task)
    res = run_trial(check_plan(plan), arm="panda")
    assert not res["dropped"], res["drop_reason"]
    seen = 0
    before = res["start"]["rotation_error_deg"]
    for s in res["steps"]:
        if s["primitive"].startswith("rotate") or s["primitive"] == "pivot":
            seen += 1
            assert s["face_match"], (task, s["index"], s["primitive"])
            tol = pinned.get(s["primitive"], 3.0)
            assert s["rotation_error_deg"] < tol, (task, s["primitive"], s["rotation_error_deg"])
        if s["primitive"] == "pivot":
            assert s["rotation_error_deg"] - before < PIVOT_ADDS_DEG, (task, before, s)
        before = s["rotation_error_deg"]
    assert seen, (task, plan["status"], [st["primitive"] for st in plan["steps"]],
                  [st["primitive"] for st in res["steps"]], res["events"])
    assert not any("no rolling path" in e for e in res["events"]), res["events"]
    if task in EXPECTED_EVENTS:  # the twin reports why the face did not end flat
        assert any(EXPECTED_EVENTS[task] in e for e in res["events"]), res["events"]


@pytest.mark.slow
@pytest.mark.parametrize("task", ["rectangular_prism_small/3", "rectangular_prism_large/3"])
def test_rotation_cannot_start_where_the_pivot_line_leaves_the_friction_cone(planned,
                                                                            task: str) -> None:
    """Physics disagrees with the plan (pinned): the line between the two pivot corners makes
    atan(l / w) > 45 degrees with the pad normal (small 56, large 53), outside the friction
    cone at mu = 1, so the object slides along the position pad instead of rolling and does
    not reach the predicted faces. See test_rolling.py."""
    plan = planned(task)
    res = run_trial(check_plan(plan), arm="panda", params=uncalibrated_params())
    rot = next(s for s in res["steps"] if s["primitive"].startswith("rotate"))
    assert not rot["face_match"]


@pytest.mark.slow
def test_rotation_of_the_large_prism_rolls_with_rubber_friction(planned) -> None:
    """The same executor with mu_high = 1.6 (> l / w = 1.33): the large prism rolls onto the
    predicted faces and its first task ends without a drop (a what-if, not the default)."""
    res = run_trial(check_plan(planned("rectangular_prism_large/1")), arm="panda",
                    params={**uncalibrated_params(), "pad_mu_high": 1.6})
    assert not res["dropped"], res["drop_reason"]
    rot = next(s for s in res["steps"] if s["primitive"].startswith("rotate"))
    assert rot["face_match"]
    assert min(res["final"]["overlap"].values()) > 0.9


@pytest.mark.slow
def test_the_roll_stops_going_on_when_the_object_twists_out_of_the_hand_plane() -> None:
    """rectangular_prism_curved/3 (physics model): the roll's continuation used to push the
    object 3 -> 19 deg out of the hand plane (a swivel about the grasp axis) and the slide
    after it dropped the object. It now stops once the object twists 3 deg further and says
    so (docs/rotation_twin.md). It is run on one convex hull (`object_slab` 0), where the roll
    twists; with the default slabs it does not. Whether the slide after it then holds depends on
    the machine:
    it held on the machines before 2026-12-22 and drops on that stop's (the roll lands 14.5 deg
    off: the rounded edges, docs/rotation_twin.md), so only the stop itself is pinned."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "plan.json"
        subprocess.run([sys.executable, "-m", "vftwin", "plan", "rectangular_prism_curved/3",
                        "--time-limit", "60", "--json", "-o", str(out)],
                       capture_output=True, text=True, check=False,
                       env={**os.environ, "VFTWIN_CACHE": "off"})
        plan = json.loads(out.read_text())
    k = next(i for i, s in enumerate(plan["steps"]) if s["family"] == "rotate")
    plan["steps"] = plan["steps"][:k + 2]  # the rotation and the slide after it
    # on one convex hull (object_slab 0), as measured: cut into slabs, the default since
    # 2026-12-22, the prism holds on more contact points and this roll no longer twists
    res = run_trial(check_plan(plan), arm="panda", params={"object_slab": 0.0})
    assert len(res["steps"]) > k, res["drop_reason"]  # the rotation itself ran to its end
    assert any(e.startswith(f"step {k}: ") and "twisted" in e for e in res["events"]), \
        res["events"]
