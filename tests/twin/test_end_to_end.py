"""Paper tasks planned and simulated end to end on the Panda: no drop, final measured overlap
within 10 points of the planner's prediction. Where physics disagrees with the plan the task is
pinned as a strict xfail with the measured reason.

Nominal outcomes are chaotic: a 10 µm change of the start grasp flips some tasks
(`python tools/twin_robustness.py` runs every paper task nominally and with five 10 µm grasp
offsets). The tasks pinned here passed in all 6 variants and the xfails failed in all 6;
hexagonal_prism_tall/1 (4 of 6 pass, the nominal drops at the pivot), square_prism/3 (4 of 6)
and hexagonal_prism_short/3 (4 of 6) are left out: their outcome is not a property of the plan.
These outcomes were measured with the hand before calibration, and are pinned with its twin
parameters (reference-uncalibrated.json; docs/calibration.md).
"""

from __future__ import annotations

import pytest

from tests.twin.handplans import uncalibrated_params
from vftwin.twin.trial import run_trial

CONE = ("rotation cannot start at mu = 1: the pivot line makes atan(l/w) > 45 deg with the "
        "pad normal, the object slides along the left pad instead of rolling (test_rolling)")
PIVOT_TIPS = ("the pivot keeps the object since issue 9 (it slid out of the low pads before) but "
              "lands 14 mm off in d: the left overlap ends at 0.59 of the predicted 1.0")
TASKS = [
    "square_prism/1",  # slides, rotate_ccw, slides, pivot
    "square_prism/2",  # move_down, slides, rotate_ccw, slides
    "square_prism/4",  # move_up, slides, pivot
    "hexagonal_prism_tall/3",  # rotate_cw, slides, pivot
    "hexagonal_prism_tall/5",  # rotate_cw, slides, pivot
    "hexagonal_prism_short/1",  # slides, rotate_cw
    "hexagonal_prism_short/2",  # rotate_cw
    "rectangular_prism_curved/2",  # move_down, rotate_cw
    "rectangular_prism_curved/4",  # move_up, slides, pivot
    "rectangular_prism_small/4",  # slides
    pytest.param("rectangular_prism_small/1", marks=pytest.mark.xfail(strict=True, reason=CONE)),
    pytest.param("rectangular_prism_large/1", marks=pytest.mark.xfail(strict=True, reason=CONE)),
    pytest.param("rectangular_prism_curved/1",
                 marks=pytest.mark.xfail(strict=True, reason=PIVOT_TIPS)),
]


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_task_end_to_end(planned, task: str) -> None:
    plan = planned(task)
    if plan["status"] != "solved":
        pytest.skip(f"planner: {plan['status']}")
    res = run_trial(plan, arm="panda", params=uncalibrated_params())
    assert not res["dropped"], res["drop_reason"]
    pred = res["final"]["predicted_overlap"]
    for side in ("left", "right"):
        assert abs(res["final"]["overlap"][side] - pred[side]) <= 0.10, (side, res["final"])
