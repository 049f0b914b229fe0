"""The two pad models (TwinParams.pad_model): after a switch to low, the pad's contacts with a
sliding object carry friction/normal = pad_mu_low x object_mu, and the slide moves the object.

Measured (floating hand, one slide of 5 mm, ticks at least 3 after the switch on which the
object slips > 2 mm/s along the pad): the low pad's ratio is 0.0500 (median and 90th
percentile) for both models on the square prism (a box) and the curved prism (a convex mesh).
`friction` needs its contact points renewed at the switch: without it the curved prism's
persistent points keep the high coefficient (median 0.26, p90 0.35 on slide_right_down).
"""

from __future__ import annotations

import pytest

from tests.twin.handplans import make_plan
from vftwin.twin.pad_probe import FrictionProbe
from vftwin.twin.plan_check import check_plan
from vftwin.twin.trial import run_trial


def _slide(obj: str, prim: str, params: dict) -> tuple[dict, FrictionProbe]:
    probe = FrictionProbe()
    res = run_trial(check_plan(make_plan(obj, "1", [prim])), arm="floating", params=params,
                    recorder=probe)
    return res, probe


def _moved(res: dict, side: str) -> float:
    before = res["start"]["measured"]["fingers"][side]["d"]
    return res["steps"][-1]["measured"]["fingers"][side]["d"] - before


@pytest.mark.parametrize("model", ["dual-surface", "friction"])
@pytest.mark.parametrize("obj", ["square_prism", "rectangular_prism_curved"])
def test_low_pad_slides_with_the_low_coefficient(model: str, obj: str) -> None:
    res, probe = _slide(obj, "slide_right_down", {"pad_model": model})
    assert res["params"]["pad_model"] == model
    tp = res["params"]
    expected = tp["pad_mu_low"] * tp["object_mu"]
    low = probe.summary()["low"]
    assert low["ticks"] >= 50  # the object really slid along the low pad
    assert abs(low["median"] - expected) < 0.005, low
    assert low["p90"] < expected + 0.01, low
    assert not res["dropped"]
    assert _moved(res, "right") < -0.003  # the 5 mm slide down moved the contact


def test_friction_model_without_renewed_contacts_keeps_the_old_coefficient() -> None:
    """The failure the renewal fixes, pinned: anchors off alone is not enough on a mesh."""
    _, probe = _slide("rectangular_prism_curved", "slide_right_down",
                      {"pad_model": "friction", "pad_renew": False})
    assert probe.summary()["low"]["median"] > 0.15
