"""docs/architecture.md, "Add an arm": a new arm is one class. Here a gantry that holds the
hand's base where it is told and counts its targets."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.twin.handplans import make_plan
from vftwin.errors import InputError
from vftwin.twin.arms import ARM_DRIVERS, MountedHand, arm_help, make_arm, register_arm
from vftwin.twin.plan_check import check_plan
from vftwin.twin.trial import run_trial


class Gantry(MountedHand):
    name = "gantry"
    help = "a test gantry holding the hand's base"
    targets = 0

    def apply(self, world, target) -> None:  # type: ignore[no-untyped-def]
        Gantry.targets += 1
        super().apply(world, target)


@pytest.fixture
def gantry() -> Iterator[None]:
    register_arm(Gantry)
    yield
    del ARM_DRIVERS["gantry"]


def test_a_registered_arm_carries_the_hand_through_a_trial(gantry: None) -> None:
    res = run_trial(check_plan(make_plan("square_prism", "1", ["move_up"])), arm="gantry")
    assert res["arm"] == "gantry" and res["arm_reach"] is None and not res["dropped"]
    assert Gantry.targets > 100
    assert "gantry (a test gantry" in arm_help()
    with pytest.raises(InputError, match="gantry"):  # the arm's name is among the choices
        make_arm("portal")
