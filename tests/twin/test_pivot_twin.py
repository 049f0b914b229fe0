"""The pivot in the twin, where the fingers are far from 90 deg (issue 9): the hand must turn
about the contact normal by the planned angle. It used to take the plan's `distal` (along the
finger) for the hand's y axis, which turned the hand about an axis 12-17 deg off the contact
normal by 92-95 deg: this square-prism pivot (fingers at 115 deg) landed 23 deg off target.
The sample is drawn with the hand it was measured with (before calibration)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vftwin.atlas.classify import classify
from vftwin.atlas.sampling import Lattice, Sample
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.plugins_builtin.twin_executors import _after_with_held_fingers, _held_tilt
from vftwin.twin.grasp_frames import Pose, rot_about
from vftwin.twin.trial import run_trial


@pytest.mark.slow
def test_square_prism_pivot_with_tilted_fingers_lands_on_target() -> None:
    obj = Catalog([]).load("square_prism")
    lat = Lattice(obj, load_hand("reference-uncalibrated"), 0.005)  # the hand it was measured with
    # the atlas sample of the measurement (seed 0), given by its state: which states the
    # sampler's walks meet depends on the model's finger angles
    gid = lat.problem.space.grasp_id("1", (-1.0, 0.0, 0.0))
    state = GraspState(gid, 0.09, 0.115, 0.035)
    pivot = next(p for p in lat.primitives if p.name == "pivot")
    assert lat.verdict(pivot, state)[1] is None
    smp = Sample("pivot", "pivot", state, True, None)
    plan = lat.plan_for(smp)
    assert plan is not None
    fa = plan.start.finger_angles
    # far from 90 deg: the case the fix is about
    assert fa is not None and abs(fa.left - 1.5708) > 0.4
    res = run_trial(plan, seed=0)
    out = classify(res, plan.to_json())
    assert out["twin"] == "success", out
    assert out["errors"]["deg"] < 10.0
    assert 80.0 < out["turned_deg"] < 100.0


class _Faces:
    def __init__(self, normals: list[tuple[float, float, float]]) -> None:
        self.faces = {str(i): SimpleNamespace(normal=np.array(n)) for i, n in enumerate(normals)}


class _Sensed:
    """The executor API's sensed values the pivot's helpers read: the object's pose and the
    finger angles."""

    def __init__(self, R: np.ndarray, angles: dict[str, float]) -> None:
        self.obj = _Faces([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)])
        self._R, self._angles = R, angles

    def object_pose(self) -> Pose:
        return Pose(self._R, np.zeros(3))

    def finger_angle(self, side: str) -> float:
        return self._angles[side]


@pytest.mark.parametrize("angle", [0.115, -0.04, 0.0])
def test_held_tilt_is_the_objects_turn_from_lying_flat_about_the_pivot_axis(angle: float) -> None:
    # rectangular_prism_curved/3's final pivot: the object held 6.6 deg turned in the hand
    axis = np.array([1.0, 0.0, 0.0])
    ex = _Sensed(rot_about(axis, angle), {"left": 1.5, "right": 1.5})
    assert _held_tilt(ex, axis) == pytest.approx(angle, abs=1e-9)  # type: ignore[arg-type]
    assert _held_tilt(ex, -axis) == pytest.approx(-angle, abs=1e-9)  # type: ignore[arg-type]


def test_pivot_final_orientation_uses_the_angles_the_fingers_are_held_at() -> None:
    obj = Catalog([]).load("square_prism")
    lat = Lattice(obj, load_hand("reference-uncalibrated"), 0.005)
    gid = lat.problem.space.grasp_id("1", (-1.0, 0.0, 0.0))
    smp = Sample("pivot", "pivot", GraspState(gid, 0.09, 0.115, 0.035), True, None)
    plan = lat.plan_for(smp)
    assert plan is not None
    step = plan.steps[-1]
    held = {
        "left": step.after.finger_angles.left - 0.1,
        "right": step.after.finger_angles.right + 0.05,
    }
    ex = _Sensed(np.eye(3), held)
    got = _after_with_held_fingers(ex, step)  # type: ignore[arg-type]
    assert got.finger_angles.left == pytest.approx(held["left"])
    assert got.finger_angles.right == pytest.approx(held["right"])
    assert got.state == step.after.state  # the grasp asked for is the plan's
    assert step.after.finger_angles.left != pytest.approx(held["left"])  # the plan untouched


@pytest.mark.slow
def test_an_object_lost_before_the_pivot_is_a_drop_not_an_executor_error(monkeypatch) -> None:
    """The pivot used to raise InputError ("not in contact with the pads") when the object had
    left the pads, which a campaign counted as a job error, not a drop (2 of 32 trials of a
    calibration's profile). The test takes the object out of the hand just before the step,
    as a slip would (test scaffolding: the twin itself never moves the object)."""
    import pybullet as pb

    from vftwin.twin import trial as trial_mod

    obj = Catalog([]).load("square_prism")
    lat = Lattice(obj, load_hand("reference"), 0.005)
    gid = lat.problem.space.grasp_id("1", (-1.0, 0.0, 0.0))
    state = GraspState(gid, 0.09, 0.115, 0.035)
    plan = lat.plan_for(Sample("pivot", "pivot", state, True, None))
    assert plan is not None and [s.primitive for s in plan.steps] == ["pivot"]
    real = trial_mod.execute_step

    def slipped_then_step(ex, step):
        w = ex.world
        pos, q = pb.getBasePositionAndOrientation(w.object_id, physicsClientId=w.client)
        pb.resetBasePositionAndOrientation(w.object_id, [pos[0] + 0.5, pos[1], pos[2]], q,
                                           physicsClientId=w.client)
        return real(ex, step)

    monkeypatch.setattr(trial_mod, "execute_step", slipped_then_step)
    res = run_trial(plan, seed=0)
    assert res["dropped"] is True and res["drop_step"] == 0, res.get("events")
