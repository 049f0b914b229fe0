"""The handover start grasp squeezes with the grip force (issue 28). An object that would not
stand on the table in its grasp orientation is handed to the hand in the air: the left pad at
its planned angle, the right closing by torque. That torque was read before the first tick,
when no contact exists and the lever falls back to 0.1 m, so the right pad pressed with
grip_force x 0.1 m / lever: 4.6 N instead of 3 N held 65 mm out. The soft pads gave way under
it, the right finger settled 4 deg from the planned chain, and the next slide, a relative
finger command, spent most of its travel unloading the pads (the atlas's irregular prisms:
"the slide carried d_right -2.2 of its -5.0 mm"). The prism is `r007_irregular_prism` of the
seed-303 random atlas (an irregular hexagon 32 x 33 mm, 22.7 mm long, 21 g)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.atlas.agreement import in_twin, twin_agrees
from vftwin.atlas.sampling import Lattice
from vftwin.authoring.build import author, prism_shape
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.objects import object_from_spec

RING = [
    (-0.010271579, -0.017043509),
    (0.010428421, -0.017043509),
    (0.016128421, -0.000743509),
    (0.014328421, 0.015556491),
    (-0.014171579, 0.015556491),
    (-0.016271579, -0.000743509),
]


@pytest.fixture(scope="module")
def lattice() -> Lattice:
    shape = prism_shape(np.array(RING), 0.0227, None, {"kind": "prism"})
    spec = author("irregular_hexagon", shape, mass=0.0210906).spec
    return Lattice(object_from_spec(spec), load_hand("reference"))


def _state(
    lat: Lattice, left: str, distal: tuple[float, float, float], dl: float, dr: float, z: float
) -> GraspState:
    return GraspState(lat.problem.space.grasp_id(left, np.array(distal)), dl, dr, z)


def test_the_handover_squeezes_with_the_grip_force(lattice):
    """Held on its side faces 45/50 mm out: the right pad's normal force at the start is the
    twin's grip force (3 N), not 0.1 m / lever times it."""
    s = _state(lattice, "1", (0.0, 0.0, 1.0), 0.045, 0.05, 0.01)
    prim = next(x for x in lattice.primitives if x.name == "slide_left_up")
    res, _ = in_twin(lattice, "slide_left_up", s, lattice.verdict(prim, s)[1])
    assert res["start_grasp"] == "handover"
    start = res["start"] if isinstance(res["start"], dict) else res["start"].model_dump()
    right = start["measured"]["fingers"]["right"]
    assert right["normal_force"] == pytest.approx(res["params"]["grip_force"], rel=0.2), right


def test_a_slide_after_the_handover_carries_its_step(lattice):
    """Held across its end caps 30/60 mm out (the object handed over): the slide along the
    right finger lands (before: it carried 2.2 of its 5 mm)."""
    s = _state(lattice, "7", (0.345438543, -0.938441374, 0.0), 0.03, 0.06, 0.015)
    prim = next(x for x in lattice.primitives if x.name == "slide_right_down")
    why = lattice.verdict(prim, s)[1]
    assert why is None, why
    twin_agrees(lattice, "slide_right_down", s, why, False)
