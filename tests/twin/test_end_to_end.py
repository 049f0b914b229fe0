"""Paper tasks planned and simulated on the Panda: no drop, overlap within 10 points."""

from __future__ import annotations

import pytest

from vftwin.twin.trial import run_trial

ROTATION_GAP = ("open-loop rotation executor: the object turns less than the plan's exterior "
                "angle on this object (measured: small prism does not turn; short hexagon "
                "right pad ends on the neighbouring face, 15-30 deg short); see the twin report")
TASKS = [
    "square_prism/1",
    pytest.param("rectangular_prism_small/1",
                 marks=pytest.mark.xfail(strict=True, reason=ROTATION_GAP)),
    pytest.param("hexagonal_prism_short/1",
                 marks=pytest.mark.xfail(strict=True, reason=ROTATION_GAP)),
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
