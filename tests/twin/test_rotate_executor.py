"""The rotate executor in the twin, on atlas rotations it stopped short (issue 9):
  * the tall hexagon and the curved prism grasped at their ends (z = H/2): the hand plane cut
    the end face and the outline the path was computed from was a 3-point sliver (no_roll,
    45 and 80 deg off flat);
  * the small prism grasped 20 mm off centre: the face passed 2.3 deg from flat in 3-D (the
    object tilted about the finger) and was rolled 20 deg on past it (off target);
  * the curved prism (rounded edges), which landed before: with the path taken from the
    twin's solid, a face read off a piece of a rounding left it 61 deg off flat.
Each is the atlas's one-step plan of the model-feasible sample (physics model, seed 0), run
with the calibrated hand; it must land within the atlas's tolerances. They run on one convex
hull (`object_slab` 0), where the executor's fixes were measured. On the default slabs the
tall hexagon's and the curved prism's end grasps (the first and third) land off (9.5 mm / 7.5
deg and 16 deg), while the atlas's model-feasible rotations land as often or more often (tall
hexagon 17 of 20 both ways, curved prism 10 of 20 on one hull, 16 of 20 on slabs).
"""

from __future__ import annotations

import numpy as np
import pytest

from vftwin.atlas.classify import classify
from vftwin.atlas.sampling import Lattice, Sample
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.twin.trial import run_trial

# object, primitive, (left face, right face, distal (object frame)), d_left, d_right, z
CASES = [
    ("hexagonal_prism_tall", "rotate_cw", ("3", "6", (0.5, -0.866025404, 0.0)), 0.095, 0.09,
     0.04),
    ("rectangular_prism_small", "rotate_ccw", ("3", "1", (1, 0, 0)), 0.085, 0.115, 0.02),
    ("rectangular_prism_curved", "rotate_ccw", ("2", "4", (0, -1, 0)), 0.07, 0.085, 0.04),
    ("rectangular_prism_curved", "rotate_ccw", ("3", "1", (1, 0, 0)), 0.05, 0.08, 0.005),
]


def _grasp_id(lat: Lattice, faces: tuple) -> int:
    """The grasp's index by its faces and distal direction (the order of the grasp space is
    not the same in every process)."""
    left, right, distal = faces
    ids = [i for i, g in enumerate(lat.problem.space.grasps)
           if (g.left_face, g.right_face) == (left, right)
           and np.allclose(g.distal, distal, atol=1e-6)]
    assert len(ids) == 1, ids
    return ids[0]


@pytest.mark.parametrize("name,primitive,faces,d_left,d_right,z", CASES)
def test_the_roll_lands_on_the_new_face(name, primitive, faces, d_left, d_right, z) -> None:
    lat = Lattice(Catalog().load(name), load_hand("reference"), 0.005)
    state = GraspState(_grasp_id(lat, faces), d_left, d_right, z)
    plan = lat.plan_for(Sample("rotate", primitive, state, True, None))
    assert plan is not None
    result = run_trial(plan, seed=0, params={"object_slab": 0.0})
    out = classify(result, plan.to_json())
    assert out["twin"] == "success", (out, result["events"])
    assert not any("short of flat" in e for e in result["events"]), result["events"]
