"""Paper tasks planned and simulated end to end on the Panda: no drop, final measured overlap
within 10 points of the planner's prediction. Where physics disagrees with the plan the task is
pinned as a strict xfail with the measured reason.

Nominal outcomes are chaotic: a 10 µm change of the start grasp flips some tasks
(`python tools/twin_robustness.py` runs every paper task nominally and with five 10 µm grasp
offsets). The tasks pinned here passed in all 6 variants and the xfails failed in all 6, with
the calibrated hand (vftwin/data/hands/reference.json) and the plans of the paper's model
(`--model reference`, tests/twin/conftest.py). Left out, their outcome not a property of the
plan: hexagonal_prism_tall/1, /3 and /5 (5 of 6 pass), hexagonal_prism_short/3 (3 of 6),
hexagonal_prism_short/4 (2 of 6), rectangular_prism_curved/1 (3 of 6).
"""

from __future__ import annotations

import pytest

from vftwin.twin.plan_check import check_plan
from vftwin.twin.trial import run_trial

ROUNDED_ROLL = ("the paper model's plan rolls the rounded-edge prism ccw from the start (both "
                "contacts end at d 120 / 80 mm) and its first slide after the roll, the left pad "
                "carrying the object 10 mm in from its tip, loses it (nominal, measured: lost "
                "contact with the left pad at step 2; docs/rotation_twin.md, last sections)")
FIRST_SLIDE = ("each finger's first slide switches closed chains, so its finger-angle change is "
               "~0 and the model expects the switch alone to move the contact 5 mm; the soft "
               "pads hold the object between the chains and it moves ~1 mm, so both contacts "
               "end one step short: 87 / 85 % of the predicted 100 % (docs/slide_twin.md)")
TASKS = [
    "square_prism/1",  # moves, slides, rotate_ccw, slides, pivot
    "square_prism/2",  # move_down, slides, rotate_ccw, slides
    "square_prism/3",  # rotate_ccw, slides, pivot
    "square_prism/4",  # move_up, slides, pivot
    "hexagonal_prism_tall/2",  # move_down, rotate_ccw
    "hexagonal_prism_tall/4",  # moves, slides, pivot
    "hexagonal_prism_short/1",  # slides, rotate_cw
    "hexagonal_prism_short/2",  # rotate_cw
    "rectangular_prism_curved/2",  # move_down, rotate_cw
    "rectangular_prism_curved/4",  # move_up, slides, pivot
    "rectangular_prism_small/1",  # rotate_cw (rolls at the calibrated mu 1.6)
    "rectangular_prism_small/4",  # slides
    "rectangular_prism_large/1",  # rotate_cw, slides
    pytest.param("rectangular_prism_curved/3",
                 marks=pytest.mark.xfail(strict=True, reason=ROUNDED_ROLL)),
    pytest.param("rectangular_prism_large/4",
                 marks=pytest.mark.xfail(strict=True, reason=FIRST_SLIDE)),
]


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_task_end_to_end(planned, task: str) -> None:
    plan = planned(task)
    if plan["status"] != "solved":
        pytest.skip(f"planner: {plan['status']}")
    res = run_trial(check_plan(plan), arm="panda")
    assert not res["dropped"], res["drop_reason"]
    pred = res["final"]["predicted_overlap"]
    for side in ("left", "right"):
        assert abs(res["final"]["overlap"][side] - pred[side]) <= 0.10, (side, res["final"])
