"""The task is set up where the Panda can follow the plan's hand path (vftwin/twin/placement.py).

`rectangular_prism_curved/3`'s pivot takes the hand 120 mm out of the Panda's reach at the
default heading (-90 deg, joint 2 at its limit); from the other side (+90 deg) the arm follows
it. Every other paper plan is in reach at the default and runs once, unchanged.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest

from vftwin.schemas.plan import PlanFile
from vftwin.schemas.trial import ArmReach, TrialResult
from vftwin.twin import placement
from vftwin.twin.grasp_frames import Pose, rot_about
from vftwin.twin.trial import run_trial, trial_record
from vftwin.twin.world import TABLE_CENTRE_XY


def _result(in_reach: bool, params: dict, events: list[str]) -> TrialResult:
    """A stand-in trial result with what run_set_up reads (not validated)."""
    reach = ArmReach(max_error_mm=0.0 if in_reach else 119.8, max_error_deg=0.0,
                     in_reach=in_reach)
    return TrialResult.model_construct(arm_reach=reach, events=events, params=params)


# the plan the out-of-reach test was measured on, pinned (the test is about placement, not
# about which plan the model finds): main's physics plan of hexagonal_prism_tall/3 at
# 09dae25 (`vftwin plan hexagonal_prism_tall/3 -o ...`), its pivot out of reach at 0 deg
PINNED = (Path(__file__).resolve().parents[1] / "data" / "plans"
          / "hexagonal_prism_tall__3.main.json")


@functools.cache
def _plan(task: str) -> PlanFile:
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
    """hexagonal_prism_tall/3 (all six robustness runs pass) approached at 180 deg: its pivot
    turns the flange back at the Panda's base, out of reach. The floating dry run replayed
    through the arm finds it out of reach too, and +90 deg in reach.
    (rectangular_prism_curved/3, the paper plan out of reach at -90 deg, is not used: whether
    its trial reaches the pivot at all depends on the machine, docs/rotation_twin.md.)"""
    # the plan this was measured on (PINNED): since issue 28 the physics model plans this task
    # otherwise (slide_chain_switch refuses its first slide, ROLL_END_TOL reorders the rest)
    plan = PlanFile.model_validate_json(PINNED.read_text())
    assert [s.primitive for s in plan.steps][:2] == ["slide_left_up", "rotate_cw"]
    # at 0 deg it left the reach until the pivot turned the hand for the finger angles it
    # holds (not the plan's): since then it stays in reach there, and 180 deg is the heading
    # whose pivot turns the flange back at the base (557 mm missed, 2026-12-25)
    fixed = run_trial(plan, params={"hand_heading": math.pi})
    assert not fixed["arm_reach"]["in_reach"]
    heading, tried = placement.choose_heading(plan, candidates=(math.pi, math.pi / 2),
                                             dry_run=trial_record)
    # out of reach both ways. Measured on one convex hull: 299 mm by the replay, 344 mm by
    # the trial, which dropped the object at the pivot and went on pressing the arc down
    # after the lost table. On slabs (the default since 2026-12-22): 5.9 mm by the replay of
    # the floating dry run (which keeps the object), 1717 mm by the Panda trial (which drops
    # it at the pivot). How far the path leaves the reach depends on what happens after it
    # leaves it; that it leaves it does not.
    assert not tried[0].in_reach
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
        return _result(h != placement.DEFAULT_HEADING, {"hand_heading": h}, ["e"])

    far = placement.Reach(placement.DEFAULT_HEADING, 0.1198, 0.17)
    near = placement.Reach(math.pi / 2, 6e-6, 0.0)
    monkeypatch.setattr(placement, "choose_heading",
                        lambda plan, params, seed=0, dry_run=None: (math.pi / 2, [far, near]))
    plan = _plan("square_prism/2")  # not run: `run` is the trial
    res = placement.run_set_up(run, plan, "panda", None, repeatable=True, dry_run=trial_record)
    assert [p and p["hand_heading"] for p in ran] == [None, pytest.approx(math.pi / 2)]
    assert res.arm_reach is not None and res.arm_reach.in_reach and res.events[1:] == ["e"]
    assert res.events[0].startswith(placement.SETUP_EVENT + " +90 deg")
    assert "119.8 mm" in res.events[0]
    assert {"events", "wall_time_s"} <= res.model_fields_set  # what its JSON will hold
    ran.clear()
    placement.run_set_up(run, plan, "panda", {"hand_heading": placement.DEFAULT_HEADING}, True,
                         dry_run=trial_record)
    assert len(ran) == 1


def test_a_plan_in_reach_runs_once_at_the_default_heading(monkeypatch) -> None:
    def no_dry_run(*a, **k):
        raise AssertionError("a plan in reach needs no dry run")

    monkeypatch.setattr(placement, "choose_heading", no_dry_run)
    res = run_trial(_plan("square_prism/2"))
    assert res["arm_reach"]["in_reach"]
    assert res["params"]["hand_heading"] == pytest.approx(placement.DEFAULT_HEADING)


def test_the_dry_run_is_the_trials_own_seed_and_parameters(monkeypatch) -> None:
    """The seed draws a noisy trial's finger and arm noise: a dry run at seed 0 measured a
    campaign trial of rectangular_prism_curved/1 in reach (0.0 mm) while the trial itself left
    the reach by 88 mm at its pivot, so it was never set up elsewhere."""
    seen: list[tuple] = []

    def path(plan, params=None, seed=0, dry_run=None):
        seen.append((params, seed))
        return [], placement.DEFAULT_HEADING

    monkeypatch.setattr(placement, "hand_path", path)
    monkeypatch.setattr(placement, "reach_along", lambda path, hand, angle: (0.0, 0.0))

    def run(params):
        return _result(False, params or {}, [])

    placement.run_set_up(run, _plan("square_prism/2"), "panda", {"mass_scale": 0.95},
                         repeatable=True, seed=796555019, dry_run=trial_record)
    assert seen == [({"mass_scale": 0.95}, 796555019)]


@pytest.mark.parametrize("closed", [False, True])
def test_trials_hand_their_seed_to_the_set_up(monkeypatch, closed: bool) -> None:
    from vftwin.control.closed_loop import run_closed_loop_trial

    got: dict = {}

    def set_up(run, plan, arm, params, repeatable, seed=0, dry_run=None):
        got.update(seed=seed, params=params, dry_run=dry_run)
        return TrialResult.model_construct()

    monkeypatch.setattr(placement, "run_set_up", set_up)
    go = run_closed_loop_trial if closed else run_trial
    go(_plan("square_prism/2"), seed=41, params={"mass_scale": 1.05})
    assert got == {"seed": 41, "params": {"mass_scale": 1.05}, "dry_run": trial_record}
