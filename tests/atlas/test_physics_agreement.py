"""The physics model's rotations agree with the twin: every rotation the model calls feasible
on the square and the curved prism (seed 0, two of each) rolls in the twin and lands within
the atlas's tolerances. Under the reference model the curved prism's feasible rotations all
failed in the full atlas (0 of 5; docs/planner.md, "Where our model differs").

Pinned with the hand before calibration (friction.high 1.0), where it was measured. With the
calibrated hand (1.6, friction pads) the curved prism's model-feasible rotations succeed 2 of 5
in the full atlas (off target): an open disagreement, docs/benchmarks.md "Feasibility atlas"."""

from __future__ import annotations

import pytest

from vftwin.atlas.run import atlas
from vftwin.model.catalog import Catalog
from vftwin.model.hand import load_hand


@pytest.fixture(scope="module")
def doc():
    objs = [Catalog().load(n) for n in ("square_prism", "rectangular_prism_curved")]
    return atlas(objs, load_hand("reference-uncalibrated"), budget=4, seed=0, families=["rotate"],
                 model="physics")


@pytest.mark.parametrize("name", ["square_prism", "rectangular_prism_curved"])
def test_every_model_feasible_rotation_succeeds_in_the_twin(doc, name):
    assert doc["model"] == "physics"
    fam = doc["objects"][name]["families"]["rotate"]
    assert fam["model_feasible"] >= 2
    assert fam["feasible_success"] == fam["model_feasible"], fam["feasible_failures"]
    for s in doc["objects"][name]["samples"]:
        if s["model_feasible"]:
            assert s["outcome"]["twin"] == "success"
            assert s["outcome"]["errors"]["d_mm"] <= doc["tolerances"]["d_mm"]
