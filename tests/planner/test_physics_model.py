"""The physics planner model: named models as data, the rolling landing, the roll's path and
the friction it needs (docs/model.md, "Named models")."""

from __future__ import annotations

import pytest

from vftwin.errors import NotFoundError
from vftwin.model.catalog import Catalog
from vftwin.model.hand import hand_from_spec, load_hand
from vftwin.model.rolling import roll_angles
from vftwin.model.rules import known_models, load_model
from vftwin.planner.api import make_problem, plan
from vftwin.planner.problem import build_problem
from vftwin.schemas import PlanFile, parse

PHYSICS = ("roll_friction", "roll_joint_limits", "pivot_engagement", "pivot_finger_skew",
           "slide_finger_skew", "move_tipping", "slide_chain_switch", "roll_engagement",
           "slide_spin", "slide_wedge", "slide_bearing", "pivot_tipping")


def _length(sp, gid: int, side: str) -> float:
    g = sp.grasps[gid]
    lo, hi = sp.obj.faces[g.face(side)].extent(g.distal)
    return hi - lo


def test_models_are_data_and_reference_switches_the_physics_off():
    assert known_models() == ["physics", "physics-touching", "reference"]
    ref, phy = load_model("reference"), load_model("physics")
    assert ref.rules.rotation_landing == "reference" and phy.rules.rotation_landing == "rolling"
    assert set(ref.disabled_constraints) == set(PHYSICS) and phy.disabled_constraints == ()
    with pytest.raises(NotFoundError, match="known: physics, physics-touching, reference"):
        load_model("nope")
    names = {m: {c.name for c in make_problem("square_prism/1", model=m).constraints}
             for m in ("reference", "physics")}
    assert names["physics"] - names["reference"] == set(PHYSICS)


def test_plan_file_records_the_model():
    for m in ("reference", "physics"):
        doc = plan("square_prism/3", model=m).to_json()
        assert doc["model"] == m
        parse(PlanFile, doc, "plan")  # the schema knows the field


@pytest.mark.parametrize("ccw", [True, False])
def test_rolling_shift_on_a_box_uses_the_old_face_on_one_pad(ccw):
    """A 30 x 40 mm cross-section: rolling keeps the corners on the pads, so one pad shifts by
    the new face's length and the other by the old face's (d +- l uses the new one twice)."""
    p = make_problem("rectangular_prism_large/2", model="physics")
    sp, g = p.space, p.start.grasp
    r = sp.rotation(g, ccw)
    old = {s: _length(sp, g, s) for s in ("left", "right")}
    new = {s: _length(sp, r.grasp, s) for s in ("left", "right")}
    assert old["left"] != pytest.approx(new["left"])  # the case where the rules differ
    want = (old["left"], -new["right"]) if ccw else (-new["left"], old["right"])
    assert sp.roll_shift(g, ccw) == pytest.approx(want, abs=1e-9)
    ref = sp.rotation_d_shift(g, ccw, rolling=False)
    assert ref == pytest.approx((r.length, -r.length) if ccw else (-r.length, r.length))


@pytest.mark.parametrize("tid", ["hexagonal_prism_tall/2", "square_prism/1"])
def test_rolling_equals_d_plus_minus_l_when_faces_are_equal(tid):
    p = make_problem(tid, model="physics")
    for ccw in (True, False):
        assert p.space.roll_shift(p.start.grasp, ccw) == pytest.approx(
            p.space.rotation_d_shift(p.start.grasp, ccw, rolling=False), abs=1e-9)


def test_rolling_equals_d_plus_minus_l_on_an_octagon(untuned_catalog):
    obj, task = Catalog([untuned_catalog]).task("octagon/around")
    p = build_problem(obj, task, load_hand(), model="physics")
    g = p.start.grasp
    for _ in range(8):
        for ccw in (True, False):
            assert p.space.roll_shift(g, ccw) == pytest.approx(
                p.space.rotation_d_shift(g, ccw, rolling=False), abs=1e-9)
        g = p.space.rotation(g, True).grasp


@pytest.mark.parametrize("tid", ["rectangular_prism_curved/1", "hexagonal_prism_tall/1",
                                 "square_prism/1", "hexagonal_prism_short/1"])
def test_the_roll_ends_where_the_closed_chain_holds_the_rolling_landing(tid):
    """At every rotation of the physics plan, the four-bar path from the finger angles before
    it ends, after the exterior angle, at the angles the model's closed chain gives the
    rolling landing (an independent check of both: the path knows nothing of d after it)."""
    p = make_problem(tid, model="physics")
    prims = {x.name: x for x in p.primitives}
    doc = plan(tid, model="physics").to_json()
    s, rolled = p.start, 0
    for st in doc["steps"]:
        prim = prims[st["primitive"]]
        if prim.family == "rotate":
            path = roll_angles(p.space, s, prim.ccw, p.angles(s))
            end = p.angles(prim.landing(p, s))
            assert path is not None and end is not None
            assert path.theta_left[0] == pytest.approx(p.angles(s)[0])
            # the object turns by the exterior angle less the position pad's start tilt
            assert 0 < path.psi[-1] <= p.space.rotation(s.grasp, prim.ccw).angle + 0.6
            # within 0.03 rad: the linkage closes the torque pad onto its corner, which the
            # model's closed chain leaves off the pad when the fingers are not parallel
            assert (path.theta_left[-1], path.theta_right[-1]) == pytest.approx(end, abs=0.03)
            rolled += 1
        s = prim.successor(p, s)
    assert rolled >= 1


def test_roll_friction_says_what_it_needs_and_a_stickier_hand_plans():
    # the hand before calibration (friction.high 1.0) cannot roll it; the calibrated one can
    doc = plan("rectangular_prism_small/1", model="physics",
               hand="reference-uncalibrated").to_json()
    assert doc["status"] == "infeasible"
    assert ("every rotation from the start is blocked by roll_friction: rolling this 30 x 20 mm"
            " cross-section needs mu >= 1.50, the pads have 1.00") in doc["message"]
    assert {b["by"] for n, b in doc["stats"]["blocked_at_start"].items()
            if n.startswith("rotate")} == {"roll_friction"}
    assert plan("rectangular_prism_small/1", model="physics").status == "solved"
    p = make_problem("rectangular_prism_small/1", model="physics", hand="reference-uncalibrated")
    con = next(c for c in p.constraints if c.name == "roll_friction")
    rot = next(x for x in p.primitives if x.name == "rotate_cw")
    why = con.check(p, p.start, "rotate_cw", rot.successor(p, p.start), None)
    assert why == "rolling this 30 x 20 mm cross-section needs mu >= 1.50, the pads have 1.00"
    sticky = hand_from_spec({**load_hand("reference-uncalibrated").spec,
                             "friction": {"high": 1.6, "low": 0.05}})
    obj, task = Catalog().task("rectangular_prism_small/1")
    q = build_problem(obj, task, sticky, model="physics")
    assert con.check(q, q.start, "rotate_cw", rot.successor(q, q.start), None) is None
    assert con.cuts_rotation(p, p.start.grasp, False)
    assert not con.cuts_rotation(q, q.start.grasp, False)


def test_roll_joint_limits_cut_rolls_whose_end_state_the_chain_accepts():
    """On the large box's start grasp, some rotations land where the closed chain holds the
    object but pass or end near a joint limit on the way: the path check cuts them, and
    only rolls the end-state check accepts are ever in question."""
    from vftwin.model.grasp import GraspState

    p = make_problem("rectangular_prism_large/1", model="physics")
    con = next(c for c in p.constraints if c.name == "roll_joint_limits")
    g, z = p.start.grasp, p.start.z
    ds = p.lattice.values(g, "d_left", p.hand.d_min, p.hand.d_max)
    cut = kept = 0
    for rot in (x for x in p.primitives if x.family == "rotate"):
        for dl in ds:
            for dr in ds:
                s = GraspState(g, dl, dr, z)
                if p.angles(s) is None or rot.successor(p, s) is None:
                    continue
                why = con.check(p, s, rot.name, rot.successor(p, s), None)
                cut += why is not None
                kept += why is None
                if why:
                    assert "joint limit" in why or "finger reaches" in why or "linkage" in why
    assert cut > 0 and kept > 0
