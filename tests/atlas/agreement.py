"""The steps every constraint-agreement test shares: one atlas sample (object, primitive,
grasp and state), the model's verdict on it, and its one-step plan run in the twin."""

from __future__ import annotations

from typing import Any

import numpy as np

from vftwin.atlas.classify import Tolerances, classify
from vftwin.atlas.sampling import Lattice, Sample
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.twin.trial import run_trial


def sample(name: str, prim_name: str, left: str, distal: tuple[float, float, float],
           d_left: float, d_right: float, z: float) -> tuple[Lattice, GraspState, str | None]:
    """The object's lattice with the reference hand, the state, and why the model refuses
    the primitive there (None: it allows it)."""
    lat = Lattice(Catalog().load(name), load_hand("reference"))
    s = GraspState(lat.problem.space.grasp_id(left, np.array(distal, dtype=float)),
                   d_left, d_right, z)
    prim = next(x for x in lat.primitives if x.name == prim_name)
    return lat, s, lat.verdict(prim, s)[1]


def in_twin(lat: Lattice, prim_name: str, s: GraspState, why: str | None
            ) -> tuple[dict[str, Any], dict[str, Any]]:
    """The trial result and its classification of the sample's one-step plan (the model's
    command where it allows the primitive, the unchecked one where it refuses it)."""
    prim = next(x for x in lat.primitives if x.name == prim_name)
    plan = lat.plan_for(Sample(prim.family, prim_name, s, why is None, why))
    assert plan is not None
    res = run_trial(plan, arm="panda", seed=0)
    return res, classify(res, plan.to_json(), Tolerances())


def twin_agrees(lat: Lattice, prim_name: str, s: GraspState, why: str | None,
                refused: bool) -> dict[str, Any]:
    """The twin's classification of the sample's one-step plan, checked to agree with the
    model: a failure where the constraint refuses the step (`refused`), else a success."""
    _, out = in_twin(lat, prim_name, s, why)
    assert out["twin"] == ("failure" if refused else "success"), out
    return out
