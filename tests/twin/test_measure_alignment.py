"""The model's pose of the object after a slide or a move, against the twin (issue 32).

The planner's closed chain for a slide is fixed to the high pad, but the twin's compliant pads
hold the object about halfway between the two finger angles; `measure.compare` takes the
model's pose from `model_align`, which says so ("mean") for slides and moves and keeps the
position pad after a rotation (docs/risk.md, "The final orientation error").
"""

from __future__ import annotations

import math
import statistics

import numpy as np
import pytest

from vftwin.schemas.plan import StepCommand

# rectangular_prism_large/4 (the paper model's plan): ten slides of both fingers with the
# fingers 4-6 deg apart; nominal, their errors against the model's pose were 3.0-5.2 deg with
# the object flat on the high pad, 1.1-1.6 halfway between the pads
SLIDE_MEDIAN_DEG = 2.5


def _command(**kw: object) -> StepCommand:
    doc = {"pads": {"left": "high", "right": "low"},
           "control": {"left": "position", "right": "torque"},
           "finger_angles": {"left": 2.0, "right": 1.0}, **kw}
    return StepCommand.model_validate(doc)


def test_slides_and_moves_put_the_model_pose_halfway_rotations_on_the_position_pad():
    from vftwin.twin.measure import model_align

    assert model_align(_command(slide={"finger": "right", "distance": 0.005})) == "mean"
    assert model_align(_command(slide={"finger": "left", "distance": 0.005},
                                pads={"left": "low", "right": "high"})) == "mean"
    assert model_align(_command(pads={"left": "low", "right": "low"},
                                arm={"motion": "translate",
                                     "distance": 0.005})) == "mean"
    tq_pos = {"left": "torque", "right": "position"}
    assert model_align(_command(rotation={"angle": 1.0}, control=tq_pos)) == "right"
    assert model_align(_command(rotation={"angle": 1.0})) == "left"
    assert model_align(None) == "left"


@pytest.mark.slow
def test_a_nominal_slide_ends_near_the_model_pose(planned) -> None:
    from vftwin.twin.plan_check import check_plan
    from vftwin.twin.trial import run_trial

    res = run_trial(check_plan(planned("rectangular_prism_large/4")), arm="panda")
    assert not res["dropped"], res["drop_reason"]
    slides = [s for s in res["steps"] if s["primitive"].startswith("slide") and s["face_match"]]
    assert len(slides) >= 4, [s["primitive"] for s in res["steps"]]
    # the object does lie between the pads: nearer the halfway angle than the high pad's
    for s in slides:
        fl, fr = s["measured"]["fingers"]["left"], s["measured"]["fingers"]["right"]
        skew = math.degrees(abs(fl["theta"] - fr["theta"]))
        if skew > 2.0:
            assert min(fl["tilt_deg"], fr["tilt_deg"]) > 0.2 * skew, (s["index"], skew, fl, fr)
    errs = [s["rotation_error_deg"] for s in slides]
    assert statistics.median(errs) < SLIDE_MEDIAN_DEG, np.round(errs, 2).tolist()
