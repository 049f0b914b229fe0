"""The `touching` closed chain (vftwin/model/kinematics.py): when the fingers are not parallel
the sliding pad touches the end of its overlap with the face that really touches, where the
paper's chain, through the proximal corner, leaves the far corner inside the pad."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspSpace
from vftwin.model.hand import load_hand
from vftwin.model.kinematics import (
    FIXED_LEFT,
    FIXED_RIGHT,
    _gap,
    finger_angles,
    touching_angles,
)
from vftwin.model.rules import load_model
from vftwin.planner.api import make_problem

HAND = load_hand("reference")
W, L = 0.025, 0.025  # the square prism's grasp: width and face length along the finger


def overlap_ends(d_slide: float, length: float) -> tuple[float, float]:
    """The ends of the sliding pad's overlap with its face, from the face's proximal edge."""
    return max(0.0, -d_slide), min(length, HAND.finger_length - d_slide)


def gaps(d_left: float, d_right: float, fixed: str, th: tuple[float, float],
         length: float = L) -> tuple[float, float]:
    d_slide = d_right if fixed == FIXED_LEFT else d_left
    lo, hi = overlap_ends(d_slide, length)
    return (_gap(HAND, d_left, d_right, W, fixed, lo, th),
            _gap(HAND, d_left, d_right, W, fixed, hi, th))


def test_the_reference_chain_puts_the_far_corner_inside_the_pad() -> None:
    """square_prism/1's start: the far corner 1.25 mm inside the right pad (issue 9)."""
    th = finger_angles(HAND, 0.1, 0.1, W, FIXED_LEFT)
    near, far = gaps(0.1, 0.1, FIXED_LEFT, th)
    assert near == pytest.approx(0.0, abs=1e-9)
    assert far < -1e-3


@pytest.mark.parametrize("fixed", [FIXED_LEFT, FIXED_RIGHT])
def test_the_touching_chain_touches_and_never_cuts_in(fixed: str) -> None:
    rng = np.random.default_rng(3)
    changed = 0
    for _ in range(300):
        dl, dr = (float(x) for x in rng.uniform(HAND.d_min, HAND.d_max, 2))
        th = touching_angles(HAND, dl, dr, W, fixed, L)
        if th is None:
            continue
        near, far = gaps(dl, dr, fixed, th)
        assert min(near, far) > -2e-5  # inside by at most 20 um (the cos(tilt) of the form)
        assert min(abs(near), abs(far)) < 2e-5  # and one end touches
        changed += th != finger_angles(HAND, dl, dr, W, fixed)
    assert changed > 30  # the rule matters on this hand: the far end touches often


def test_where_the_proximal_corner_touches_it_is_the_papers_chain() -> None:
    rng = np.random.default_rng(4)
    same = 0
    for _ in range(300):
        dl, dr = (float(x) for x in rng.uniform(HAND.d_min, HAND.d_max, 2))
        ref = finger_angles(HAND, dl, dr, W, FIXED_LEFT)
        if ref is None or gaps(dl, dr, FIXED_LEFT, ref)[1] < 0:
            continue
        assert touching_angles(HAND, dl, dr, W, FIXED_LEFT, L) == ref
        same += 1
    assert same > 30


def test_a_face_past_the_fingertip_touches_the_pads_tip() -> None:
    """The sliding face reaches past the fingertip: the pad's tip bears on it, not the
    face's distal corner (which no pad is under)."""
    length = 0.08
    for dl in np.linspace(HAND.d_min, HAND.d_max, 40):
        dr = HAND.finger_length - 0.03  # the face's last 50 mm lie past the tip
        ref = finger_angles(HAND, float(dl), dr, W, FIXED_LEFT)
        if ref is None or gaps(float(dl), dr, FIXED_LEFT, ref, length)[1] >= 0:
            continue
        th = touching_angles(HAND, float(dl), dr, W, FIXED_LEFT, length)
        assert th is not None
        near, tip = gaps(float(dl), dr, FIXED_LEFT, th, length)
        assert tip == pytest.approx(0.0, abs=2e-5)
        assert near > 0
        return
    pytest.fail("no state with the far end inside the pad")


def test_the_models_pick_their_chain() -> None:
    assert load_model("physics-touching").rules.closed_chain == "touching"
    assert load_model("physics").rules.closed_chain == "reference"
    assert load_model("reference").rules.closed_chain == "reference"
    phys = make_problem("square_prism/1", model="physics-touching")
    ref = make_problem("square_prism/1")
    s = phys.start
    assert ref.angles(s) == finger_angles(HAND, s.d_left, s.d_right, W, FIXED_LEFT)
    got = phys.angles(s)
    assert got == touching_angles(HAND, s.d_left, s.d_right, W, FIXED_LEFT, L)
    # the far corner was 1.25 mm inside the right pad; now it touches, the near one is off
    assert abs(got[1] - ref.angles(s)[1]) > math.radians(0.2)
    near, far = gaps(s.d_left, s.d_right, FIXED_LEFT, got)
    assert far == pytest.approx(0.0, abs=2e-5) and near > 1e-3


def test_the_grasp_space_caches_each_chain_apart() -> None:
    obj = Catalog([]).load("square_prism")
    sp = GraspSpace(obj, HAND)
    gid = sp.grasp_id("4", (0.0, 1.0, 0.0))
    a = sp.angles(gid, 0.1, 0.1, None, "touching")
    b = sp.angles(gid, 0.1, 0.1, None, "reference")
    assert a != b
    assert sp.angles(gid, 0.1, 0.1, None, "touching") == a


def test_a_roll_verdict_of_one_chain_never_serves_the_other() -> None:
    """The models share a grasp space; roll_joint_limits' table once held the verdict of
    whichever chain asked first (a physics plan made the touching model's curved/2 plan
    differ from its plan in a new process)."""
    from vftwin.plugins_builtin.physics import RollJointLimits

    con = RollJointLimits()
    touch = make_problem("square_prism/1", model="physics-touching")
    ref = make_problem("square_prism/1", model="physics")
    assert touch.space is ref.space
    s = replace(touch.start, d_left=0.08, d_right=0.07)
    # this cw roll ends within the margin of a joint limit on one chain only
    fresh_touch, fresh_ref = con._why(touch, s, False), con._why(ref, s, False)
    assert (fresh_touch is None) != (fresh_ref is None)
    for first, second, want in ((ref, touch, fresh_touch), (touch, ref, fresh_ref)):
        touch.space.__dict__.pop("_roll_limits", None)
        con.check(first, s, "rotate_cw", s, None)
        assert con.check(second, s, "rotate_cw", s, None) == want
