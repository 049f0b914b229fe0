"""The slide's grip in the twin (issue 9): the torque finger squeezes with the grip force at
the lever it has before the pads switch, not at the 0.1 m default that a lever read in the
tick after the switch (when the object has no contact points yet) gave."""

from __future__ import annotations

from typing import Any

import pytest

pytest.importorskip("pybullet")

from vftwin.atlas.sampling import Lattice  # noqa: E402
from vftwin.model.catalog import Catalog  # noqa: E402
from vftwin.model.grasp import GraspState  # noqa: E402
from vftwin.model.hand import load_hand  # noqa: E402
from vftwin.model.rules import DEFAULT_MODEL  # noqa: E402
from vftwin.planner.planfile import build_plan, snapshot  # noqa: E402
from vftwin.planner.search import SearchResult  # noqa: E402
from vftwin.schemas.plan import PlanFile  # noqa: E402
from vftwin.twin.params import TwinParams  # noqa: E402
from vftwin.twin.trial import run_trial  # noqa: E402


def one_step_plan(primitive: str, d_left: float, d_right: float) -> PlanFile:
    lat = Lattice(Catalog([]).load("rectangular_prism_large"), load_hand("reference"), 0.005,
                  DEFAULT_MODEL)
    prob = lat.problem
    before = GraspState(prob.space.grasp_id("5", (0.0, -1.0, 0.0)), d_left, d_right, 0.01)
    prim = next(p for p in prob.primitives if p.name == primitive)
    after = prim.successor(prob, before)
    assert after is not None
    doc = build_plan(prob, SearchResult("solved", [primitive], [before, after], 1.0),
                     strategy="test", heuristic="none", weight=1.0)
    return doc.model_copy(update={"start": snapshot(prob, before)})


class TorqueLog:
    """A trial recorder: the torque commanded to the right finger in each tick of step 1
    while the left pad is low."""

    def __init__(self) -> None:
        self.step = 0
        self.torques: list[float] = []

    def progress(self, i: int, n: int, what: str) -> None:
        self.step = i

    def attach(self, world: Any) -> None:
        world.on_tick.append(self._tick)

    def finish(self, *args: Any) -> None:
        return None

    def _tick(self, w: Any) -> None:
        cmd = w.fingers["right"]
        if self.step == 1 and w.pad_state["left"] == "low" and cmd.mode == "torque":
            self.torques.append(cmd.torque)


def test_slide_squeezes_with_the_grip_force_at_its_lever() -> None:
    plan = one_step_plan("slide_left_down", 0.045, 0.04)
    log = TorqueLog()
    res = run_trial(plan, seed=0, recorder=log, progress=log.progress)
    assert not res["dropped"], res["drop_reason"]
    assert log.torques, "the right finger was not torque-controlled during the slide"
    grip = TwinParams().grip_force
    # the right pad touches the object's corner at d_right = 40 mm: 3 N x 0.04 m, not 0.3 N m
    assert max(log.torques) == pytest.approx(grip * 0.04, rel=0.1)
