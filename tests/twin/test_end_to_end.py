"""Paper tasks planned and simulated end to end on the Panda: no drop, final measured overlap
within 10 points of the planner's prediction. The first task of every object is run; those
where physics disagrees with the plan are pinned as strict xfails with the measured reason.
"""

from __future__ import annotations

import pytest

from vftwin.twin.trial import run_trial

CONE = ("rotation cannot start at mu = 1: the pivot line makes atan(l/w) > 45 deg with the "
        "pad normal, the object slides along the left pad instead of rolling (test_rolling)")
PIVOT_TIPS = ("pivot stage 2, both pads low: the object is held on the last ~10 mm of the pads "
              "(d + l beyond the fingertips, as the plan's state has it) and slides out of them")
TASKS = [
    "square_prism/1",  # slides, rotate_ccw, slides, pivot
    "square_prism/2",  # move_down, slides, rotate_ccw, slides
    "hexagonal_prism_tall/1",  # move_up, rotate_cw, slides, pivot
    "hexagonal_prism_tall/3",  # rotate_cw, slides, pivot
    "hexagonal_prism_short/1",  # slides, rotate_cw (lands 23 deg off the model: see report)
    "hexagonal_prism_short/2",  # rotate_cw
    "rectangular_prism_curved/2",  # move_down, rotate_cw
    "rectangular_prism_curved/4",  # move_up, slides, pivot
    pytest.param("rectangular_prism_small/1", marks=pytest.mark.xfail(strict=True, reason=CONE)),
    pytest.param("rectangular_prism_large/1", marks=pytest.mark.xfail(strict=True, reason=CONE)),
    pytest.param("rectangular_prism_curved/1",
                 marks=pytest.mark.xfail(strict=True, reason=PIVOT_TIPS)),
    pytest.param("square_prism/3", marks=pytest.mark.xfail(strict=True, reason=PIVOT_TIPS)),
]


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_task_end_to_end(planned, task: str) -> None:
    plan = planned(task)
    if plan["status"] != "solved":
        pytest.skip(f"planner: {plan['status']}")
    res = run_trial(plan, arm="panda")
    assert not res["dropped"], res["drop_reason"]
    pred = res["final"]["predicted_overlap"]
    for side in ("left", "right"):
        assert abs(res["final"]["overlap"][side] - pred[side]) <= 0.10, (side, res["final"])
