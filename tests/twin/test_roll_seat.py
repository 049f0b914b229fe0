"""The roll seats the new face (docs/slide_twin.md, "seating the roll"): after the flat check
(`roll_flat_tol_deg`, 1.5 deg) the position finger creeps on until the face lies within
`roll_seat_tol_deg` (0.5 deg) of the pad. Without the seating (`roll_seat_tol_deg` 1.5) the
same rolls end 0.9-1.2 deg off the pad, the face resting on one end of the soft pad, and the
slide after the roll seats it and moves that pad's contact beyond its step. Measured on two of
tests/twin/test_rotate_executor.py's atlas rolls (the calibrated hand, default slabs)."""

from __future__ import annotations

from typing import Any

import pytest

import vftwin.plugins_builtin.twin_executors as te
from tests.twin.test_rotate_executor import CASES, _grasp_id
from vftwin.atlas.sampling import Lattice, Sample
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.twin.trial import run_trial

ROLLS = [c for c in CASES if c[0] in ("hexagonal_prism_tall", "rectangular_prism_small")]


def _face_off_pad_deg(monkeypatch, case: tuple, params: dict[str, Any]) -> float:
    """How far (deg) the roll's new face lies from flat on the position pad when the roll
    ends, read by wrapping the rotate executor."""
    name, primitive, faces, d_left, d_right, z = case
    lat = Lattice(Catalog().load(name), load_hand("reference"), 0.005)
    state = GraspState(_grasp_id(lat, faces), d_left, d_right, z)
    plan = lat.plan_for(Sample("rotate", primitive, state, True, None))
    assert plan is not None
    ends: list[float] = []
    rotate = te.rotate

    def measured(ex: Any, step: Any) -> None:
        rotate(ex, step)
        ccw = te._turns_ccw(step)
        pos = "right" if ccw else "left"
        face = str(getattr(step.after.state, f"{pos}_face"))
        ends.append(te._to_flat_deg(ex, pos, face, ccw))

    monkeypatch.setattr(te, "rotate", measured)
    result = run_trial(plan, seed=0, params=params)
    assert not result["dropped"], result["drop_reason"]
    assert len(ends) == 1, ends
    return ends[0]


@pytest.mark.parametrize("case", ROLLS, ids=[f"{c[0]}-{c[1]}" for c in ROLLS])
def test_the_roll_ends_with_the_face_seated(monkeypatch, case: tuple) -> None:
    seated = _face_off_pad_deg(monkeypatch, case, {})
    unseated = _face_off_pad_deg(monkeypatch, case, {"roll_seat_tol_deg": 1.5})
    assert abs(seated) <= 0.5, seated
    assert 0.5 < unseated <= 1.5, unseated  # what the flat check alone leaves
