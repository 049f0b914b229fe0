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
def test_the_replayed_path_measures_the_shortfall_of_a_trial_out_of_reach() -> None:
    """hexagonal_prism_tall/3 (all six robustness runs pass) approached at 0 deg: its pivot
    turns the flange back at the Panda's base, out of reach. The floating dry run replayed
    through the arm finds it out of reach too, and +90 deg in reach.
    (rectangular_prism_curved/3, the paper plan out of reach at -90 deg, is not used: whether
    its trial reaches the pivot at all depends on the machine, docs/rotation_twin.md.)"""
    plan = _plan("hexagonal_prism_tall/3")
    fixed = run_trial(plan, params={"hand_heading": 0.0})
    assert not fixed["arm_reach"]["in_reach"]
    heading, tried = placement.choose_heading(plan, candidates=(0.0, math.pi / 2))
    # measured 299 mm by the replay, 344 mm by the trial, which dropped the object at the
    # pivot and went on pressing the arc down after the lost table: both far out of reach
    assert not tried[0].in_reach and tried[0].max_error_m > 0.1
    assert fixed["arm_reach"]["max_error_mm"] > 100.0
    assert heading == pytest.approx(math.pi / 2) and tried[-1].in_reach
    assert tried[-1].max_error_m < 1e-4


def test_a_run_out_of_reach_is_run_again_where_the_arm_follows_it(monkeypatch) -> None:
    """run_set_up: a repeatable trial that left the arm's reach at the default heading is run
    again at the heading choose_heading finds, and its first event says so; one in reach is
    run once; a trial whose parameters set the heading is never moved."""
    ran: list[dict | None] = []

    def run(params):
        ran.append(params)
        h = (params or {}).get("hand_heading", placement.DEFAULT_HEADING)
        return {"arm_reach": {"in_reach": h != placement.DEFAULT_HEADING}, "events": ["e"],
                "params": {"hand_heading": h}}

    far = placement.Reach(placement.DEFAULT_HEADING, 0.1198, 0.17)
    near = placement.Reach(math.pi / 2, 6e-6, 0.0)
    monkeypatch.setattr(placement, "choose_heading",
                        lambda plan, params: (math.pi / 2, [far, near]))
    res = placement.run_set_up(run, {}, "panda", None, repeatable=True)
    assert [p and p["hand_heading"] for p in ran] == [None, pytest.approx(math.pi / 2)]
    assert res["arm_reach"]["in_reach"] and res["events"][1:] == ["e"]
    assert res["events"][0].startswith(placement.SETUP_EVENT + " +90 deg")
    assert "119.8 mm" in res["events"][0]
    ran.clear()
    placement.run_set_up(run, {}, "panda", {"hand_heading": placement.DEFAULT_HEADING}, True)
    assert len(ran) == 1


def test_a_plan_in_reach_runs_once_at_the_default_heading(monkeypatch) -> None:
    def no_dry_run(*a, **k):
        raise AssertionError("a plan in reach needs no dry run")

    monkeypatch.setattr(placement, "choose_heading", no_dry_run)
    res = run_trial(_plan("square_prism/2"))
    assert res["arm_reach"]["in_reach"]
    assert res["params"]["hand_heading"] == pytest.approx(placement.DEFAULT_HEADING)
