"""The atlas's classification of trial results, on hand-made results (no simulation)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from vftwin.atlas.classify import Tolerances, classify
from vftwin.atlas.summary import by_family

HAND = {"theta_left_max": 2.37, "theta_right_min": 0.77}
EYE = np.eye(3).tolist()


def rot_z(deg: float) -> list[list[float]]:
    a = math.radians(deg)
    return [[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]]


def measured(R: Any = EYE, y: float = 0.05, theta: tuple[float, float] = (1.6, 1.5)
             ) -> dict[str, Any]:
    return {"object_in_hand": {"R": R, "position": [0.03, y, 0.0]},
            "fingers": {"left": {"face": "1", "theta": theta[0], "d": 0.05, "z": 0.0},
                        "right": {"face": "3", "theta": theta[1], "d": 0.05}}}


def step(d: tuple[float, float] = (0.4, -1.2), z: float = 0.3, deg: float = 1.0,
         faces: tuple[str, str] = ("1", "3"), meas: dict[str, Any] | None = None
         ) -> dict[str, Any]:
    match = faces == ("1", "3")
    return {"face_match": match, "rotation_error_deg": deg,
            "fingers": {"left": {"measured_face": faces[0], "predicted_face": "1",
                                 "d_error_mm": d[0] if match else None,
                                 "z_error_mm": z if match else None},
                        "right": {"measured_face": faces[1], "predicted_face": "3",
                                  "d_error_mm": d[1] if match else None, "z_error_mm": None}},
            "measured": meas or measured()}


def result(st: dict[str, Any] | None = None, *, dropped: bool = False, drop_step: int | None = None,
           events: list[str] | None = None, start_match: bool = True) -> dict[str, Any]:
    return {"dropped": dropped, "drop_step": drop_step,
            "drop_reason": "lost contact with the left pad" if dropped else None,
            "events": events or [],
            "start": {"face_match": start_match, "measured": measured(),
                      "fingers": {"left": {"measured_face": "1" if start_match else "2"},
                                  "right": {"measured_face": "3"}}},
            "steps": [st] if st is not None else []}


def plan(rotation_deg: float | None = None) -> dict[str, Any]:
    s: dict[str, Any] = {"primitive": "x"}
    if rotation_deg is not None:
        s["rotation"] = {"angle": math.radians(rotation_deg)}
    return {"steps": [s], "hand_spec": HAND}


def test_a_landing_within_the_tolerances_is_a_success_with_its_errors():
    out = classify(result(step()), plan())
    assert out["twin"] == "success" and out["kind"] is None
    assert out["errors"] == {"d_mm": 1.2, "z_mm": 0.3, "deg": 1.0}  # the worse finger's |d|


@pytest.mark.parametrize("kw", [{"d": (0.0, 6.0)}, {"z": -5.5}, {"deg": 12.0}])
def test_beyond_a_tolerance_is_off_target(kw):
    out = classify(result(step(**kw)), plan())
    assert (out["twin"], out["kind"]) == ("failure", "off_target")
    assert classify(result(step(**kw)), plan(), Tolerances(10.0, 10.0, 15.0))["twin"] == "success"


def test_other_faces_without_a_limit_are_off_target():
    out = classify(result(step(faces=("2", "4"))), plan())
    assert out["kind"] == "off_target" and out["errors"] is None and "2/4" in out["why"]


def test_drops_are_told_apart_by_how_far_the_object_moved_toward_the_fingertips():
    far = step(meas=measured(y=0.05 + 0.02))
    near = step(meas=measured(y=0.05 + 0.002))
    assert classify(result(far, dropped=True, drop_step=0), plan())["kind"] == "slid_out"
    assert classify(result(near, dropped=True, drop_step=0), plan())["kind"] == "drop"


def test_a_start_grasp_the_twin_did_not_establish():
    assert classify(result(None, dropped=True, drop_step=-1), plan())["kind"] == "no_start_grasp"
    assert classify(result(step(), start_match=False), plan())["kind"] == "no_start_grasp"


def test_rotations_that_barely_turn_do_not_roll():
    st = step(faces=("1", "3"), deg=80.0, meas=measured(R=rot_z(10.0)))
    out = classify(result(st), plan(rotation_deg=90.0))
    assert out["kind"] == "no_roll" and out["turned_deg"] == pytest.approx(10.0, abs=1e-6)
    turned = step(deg=20.0, meas=measured(R=rot_z(70.0)))
    assert classify(result(turned), plan(rotation_deg=90.0))["kind"] == "off_target"


def test_joint_limits_from_the_events_or_the_measured_angles():
    st = step(faces=("2", "4"), meas=measured(R=rot_z(60.0)))
    ev = ["step 0: rotate_cw ended with face 2 20.0 deg off flat on the left pad: the left "
          "finger stopped at its joint limit (2.370 rad)"]
    assert classify(result(st, events=ev), plan(rotation_deg=90.0))["kind"] == "joint_limit"
    at = step(d=(9.0, 0.0), meas=measured(theta=(1.6, 0.7705)))
    assert classify(result(at), plan())["kind"] == "joint_limit"
    # the same errors with the fingers away from their limits: off target
    assert classify(result(step(d=(9.0, 0.0))), plan())["kind"] == "off_target"


def slide_plan(finger: str = "left", mm: float = 5.0) -> dict[str, Any]:
    st = {"d_left": 0.08, "d_right": 0.09, "z": 0.0}
    after = {**st, f"d_{finger}": st[f"d_{finger}"] + mm / 1e3}
    return {"steps": [{"primitive": f"slide_{finger}_up", "slide": {"finger": finger,
                                                                    "distance": mm / 1e3},
                       "after": {"state": after}}],
            "start": {"state": st}, "hand_spec": HAND}


def with_start_errors(res: dict[str, Any], d: tuple[float, float]) -> dict[str, Any]:
    for side, e in zip(("left", "right"), d, strict=True):
        res["start"]["fingers"][side]["d_error_mm"] = e
    return res


@pytest.mark.parametrize("start_err, after_err, done", [
    ((0.0, 0.0), (-4.7, 0.0), False),  # carried 0.3 of 5 mm: within 5 mm, not done
    ((0.0, 0.0), (-2.0, 0.0), True),  # 3 of 5 mm
    ((1.5, 0.0), (-1.2, 0.0), False),  # from 1.5 mm past its start to 1.2 short: 2.3 mm
    ((-1.0, 0.0), (-1.0, 0.0), True),  # started 1 mm short, slid the whole step
])
def test_a_slide_that_carries_its_contact_less_than_half_its_step_is_off_target(
        start_err, after_err, done):
    res = with_start_errors(result(step(d=after_err)), start_err)
    out = classify(res, slide_plan())
    assert out["twin"] == ("success" if done else "failure"), out
    if not done:
        assert out["kind"] == "off_target" and out["why"].startswith("the slide carried d_left")
    # the right finger's slide is judged by the right finger's d
    assert classify(with_start_errors(result(step(d=after_err[::-1])), start_err[::-1]),
                    slide_plan("right"))["twin"] == out["twin"]


def test_an_executor_error_is_its_own_kind():
    out = classify({"error": "pivot: the object is not in contact with the pads"}, plan())
    assert out["kind"] == "twin_error" and "not in contact" in out["why"]


def _rec(fam: str, feasible: bool, ok: bool, d: float = 1.0) -> dict[str, Any]:
    outcome = ({"twin": "success", "kind": None, "errors": {"d_mm": d, "z_mm": 0.5, "deg": 2.0}}
               if ok else {"twin": "failure", "kind": "drop", "errors": None})
    return {"family": fam, "model_feasible": feasible, "outcome": outcome}


def test_summary_shares_kinds_and_medians():
    recs = [_rec("slide", True, True, 1.0), _rec("slide", True, True, 3.0),
            _rec("slide", True, False), _rec("slide", False, True, 8.0),
            _rec("slide", False, False), {"family": "slide", "model_feasible": False,
                                          "outcome": None}]
    s = by_family(recs)["slide"]
    assert s["not_executable_model_feasible"] == 0
    assert (s["samples"], s["not_executable"], s["model_feasible"], s["model_infeasible"]) == \
        (6, 1, 3, 2)
    assert s["feasible_success_share"] == pytest.approx(2 / 3, abs=1e-4)
    assert s["infeasible_success_share"] == 0.5
    assert s["feasible_failures"] == {"drop": 1} and s["infeasible_failures"] == {"drop": 1}
    assert s["median_landing_error"]["d_mm"] == 3.0  # median of 1, 3, 8
    lo, hi = s["feasible_success_interval"]
    assert 0.0 < lo < 2 / 3 < hi < 1.0  # 2 of 3: a wide interval around the share
    assert by_family([_rec("pivot", False, True)])["pivot"]["feasible_success_interval"] is None


def test_the_atlas_table_gives_each_share_its_interval():
    """Five successes in five say only that the share is above 57 %: the table says so
    beside the share (the issue's 95 % target needs far more samples to be shown)."""
    from vftwin.atlas.summary import table

    recs = [_rec("rotate", True, True) for _ in range(5)]
    doc = {"objects": {"box": {"seconds": 1.0, "samples": recs,
                               "families": by_family(recs)}}}
    row = next(line for line in table(doc).splitlines() if line.startswith("rotate"))
    assert "100%" in row and "57-100" in row


def test_the_turn_a_rotation_must_show_is_the_one_the_plan_predicts_in_the_hand():
    """Fingers that swing far carry the object round with them: a 90 deg roll of the large
    prism from fingers at 127/119 deg to 68/53 deg turns it in the hand by only ~16 deg
    (the atlas once called such rotations no_roll at 20 deg turned)."""
    import random

    from tests.twin.handplans import ROOT
    from vftwin.atlas.classify import predicted_turn_deg
    from vftwin.atlas.sampling import Lattice
    from vftwin.model.hand import load_hand
    from vftwin.model.objects import load_object_file
    from vftwin.schemas import Snapshot
    from vftwin.twin.grasp_frames import snapshot_chain

    obj = load_object_file(ROOT / "objects" / "rectangular_prism_large" / "object.json")
    lat = Lattice(obj, load_hand("reference"), 0.005)
    smps = [s for s in lat.samples(random.Random(f"0:{obj.name}"), 10, ["rotate"])
            if s.feasible]
    # the documents the classifier reads (as from a plan file)
    plans = [p.to_json() for p in map(lat.plan_for, smps) if p is not None]
    assert plans
    hand = load_hand("reference")
    for p in plans:
        # flat on the start chain's pad before (the left unless only the right chain holds
        # the start), on the position pad after: the exterior angle less the angle between
        # the two pads' directions
        th0, th1 = p["start"]["finger_angles"], p["steps"][0]["after"]["finger_angles"]
        pos = "right" if p["steps"][0]["primitive"] == "rotate_ccw" else "left"
        before = snapshot_chain(obj, Snapshot.model_validate(p["start"]), hand)
        want = abs(90.0 - abs(math.degrees(th1[pos] - th0[before])))
        assert predicted_turn_deg(p) == pytest.approx(want, abs=1.0)
        assert predicted_turn_deg(p) < 45.0
    p = plans[0]
    turned = step(deg=3.0, meas=measured(R=rot_z(0.8 * predicted_turn_deg(p))))
    assert classify(result(turned), p)["kind"] != "no_roll"
    barely = step(deg=3.0, meas=measured(R=rot_z(0.1 * predicted_turn_deg(p))))
    assert classify(result(barely), p)["kind"] == "no_roll"
