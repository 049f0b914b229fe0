"""The task is set up where the Panda can follow the plan's hand path (vftwin/twin/placement.py).

`rectangular_prism_curved/3`'s pivot takes the hand 120 mm out of the Panda's reach at the
default heading (-90 deg, joint 2 at its limit); from the other side (+90 deg) the arm follows
it. Every other paper plan is in reach at the default and runs once, unchanged.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from vftwin.twin import placement
from vftwin.twin.grasp_frames import Pose, rot_about
from vftwin.twin.trial import run_trial
from vftwin.twin.world import TABLE_CENTRE_XY


@functools.cache
def _plan(task: str) -> dict:
    from vftwin.planner.api import plan

    return plan(task, time_limit=60)


def test_turned_is_a_rotation_about_the_table_centre() -> None:
    c = np.array([*TABLE_CENTRE_XY, 0.0])
    p = Pose(rot_about(np.array([1.0, 0.0, 0.0]), 0.3), c + np.array([0.1, 0.0, 0.05]))
    q = placement.turned(p, math.pi / 2)
    assert q.t == pytest.approx(c + np.array([0.0, 0.1, 0.05]), abs=1e-12)
    assert q.R == pytest.approx(rot_about(np.array([0.0, 0.0, 1.0]), math.pi / 2) @ p.R)
    assert placement.turned(p, 0.0).t == pytest.approx(p.t)


@pytest.mark.slow
def test_a_plan_out_of_reach_is_set_up_where_the_arm_follows_it() -> None:
    plan = _plan("rectangular_prism_curved/3")
    # at the default heading, as given: the pivot leaves the arm's reach
    fixed = run_trial(plan, params={"hand_heading": placement.DEFAULT_HEADING})
    assert not fixed["arm_reach"]["in_reach"]
    assert not any(e.startswith(placement.SETUP_EVENT) for e in fixed["events"])
    # the dry run replayed through the arm measures the same shortfall as the trial did
    heading, tried = placement.choose_heading(plan)
    assert tried[0].max_error_m * 1e3 == pytest.approx(fixed["arm_reach"]["max_error_mm"],
                                                       abs=1.0)
    assert heading == pytest.approx(math.pi / 2) and tried[-1].in_reach
    # unset: set up there, and said so
    res = run_trial(plan)
    assert res["params"]["hand_heading"] == pytest.approx(math.pi / 2)
    assert res["arm_reach"]["in_reach"]
    assert res["events"][0].startswith(placement.SETUP_EVENT)
    assert "119." in res["events"][0] or "120." in res["events"][0]


def test_a_plan_in_reach_runs_once_at_the_default_heading(monkeypatch) -> None:
    def no_dry_run(*a, **k):
        raise AssertionError("a plan in reach needs no dry run")

    monkeypatch.setattr(placement, "choose_heading", no_dry_run)
    res = run_trial(_plan("square_prism/2"))
    assert res["arm_reach"]["in_reach"]
    assert res["params"]["hand_heading"] == pytest.approx(placement.DEFAULT_HEADING)
