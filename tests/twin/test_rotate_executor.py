"""The rotate executor in the twin, on atlas rotations it stopped short (issue 9):
  * the tall hexagon and the curved prism grasped at their ends (z = H/2): the hand plane cut
    the end face and the outline the path was computed from was a 3-point sliver (no_roll,
    45 and 80 deg off flat);
  * the small prism grasped 20 mm off centre: the face passed 2.3 deg from flat in 3-D (the
    object tilted about the finger) and was rolled 20 deg on past it (off target);
  * the curved prism (rounded edges), which landed before: with the path taken from the
    twin's solid, a face read off a piece of a rounding left it 61 deg off flat.
Each is the atlas's one-step plan of the model-feasible sample (physics model, seed 0), run
with the calibrated hand; it must land within the atlas's tolerances.
"""

from __future__ import annotations

import pytest

from vftwin.atlas.classify import classify
from vftwin.atlas.sampling import Lattice, Sample
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.twin.trial import run_trial

CASES = [
    ("hexagonal_prism_tall", "rotate_cw", GraspState(4, 0.095, 0.09, 0.04)),
    ("rectangular_prism_small", "rotate_ccw", GraspState(3, 0.085, 0.115, 0.02)),
    ("rectangular_prism_curved", "rotate_ccw", GraspState(3, 0.07, 0.085, 0.04)),
    ("rectangular_prism_curved", "rotate_ccw", GraspState(1, 0.05, 0.08, 0.005)),
]


@pytest.mark.parametrize("name,primitive,state", CASES)
def test_the_roll_lands_on_the_new_face(name, primitive, state) -> None:
    lat = Lattice(Catalog().load(name), load_hand("reference"), 0.005)
    plan = lat.plan_for(Sample("rotate", primitive, state, True, None))
    assert plan is not None
    result = run_trial(plan, seed=0)
    out = classify(result, plan)
    assert out["twin"] == "success", (out, result["events"])
    assert not any("short of flat" in e for e in result["events"]), result["events"]
