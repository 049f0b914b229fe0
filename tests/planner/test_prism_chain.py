"""The closed chain on a general convex prism (issue 28): each face's `d` counts from its own
proximal edge, and the chain puts the other pad on the other face's real proximal corner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vftwin.model.hand import load_hand
from vftwin.model.kinematics import (
    FIXED_LEFT,
    FIXED_RIGHT,
    closed_chain_angles,
    finger_angles,
    proximal_offset,
)
from vftwin.model.objects import object_from_spec
from vftwin.planner import bench_objects as bo


def _e(t: float) -> np.ndarray:
    return np.array([math.cos(t), math.sin(t)])


def _n(side: str, t: float) -> np.ndarray:  # a pad's normal toward the object
    return np.array([math.sin(t), -math.cos(t)]) if side == "left" else np.array(
        [-math.sin(t), math.cos(t)])


@pytest.fixture(scope="module")
def tt():
    ring = bo.truncated_triangle_ring(0.045, (0.004, 0.008, 0.012))
    return object_from_spec(bo._build("tt_chain", bo._ring_shape(ring, 0.06)))


def _grasps(obj):
    """(left face, right face, distal, width) of every side-face grasp with distal in the
    section's plane, both senses."""
    out = []
    for f in bo.side_faces(obj):
        o = obj.opposite_face(f)
        if o is None:
            continue
        u = np.cross(obj.faces[f].normal, bo.AXIS)
        w = float((obj.faces[f].centroid - obj.faces[o].centroid) @ obj.faces[f].normal)
        out += [(f, o, u, w), (f, o, -u, w)]
    return out


def test_the_truncated_triangle_has_offsets(tt):
    offs = [proximal_offset(tt, f, o, u) for f, o, u, _w in _grasps(tt)]
    assert len(offs) == 12 and min(abs(x) for x in offs) > 1e-3  # every pair is offset
    # the offset is the other face's edge less this face's, whichever face is left
    f, o, u, _w = _grasps(tt)[0]
    assert proximal_offset(tt, o, f, u) == pytest.approx(-proximal_offset(tt, f, o, u))


@pytest.mark.parametrize("chain", ["reference", "touching"])
def test_the_other_pad_touches_the_other_faces_real_corner(tt, chain):
    hand = load_hand()
    fw, wp = hand.finger_width, hand.palm_width
    J = np.array([wp, 0.0])
    checked = 0
    for f, o, u, w in _grasps(tt):
        off = proximal_offset(tt, f, o, u)
        lengths = {FIXED_LEFT: 1e-12, FIXED_RIGHT: 1e-12}  # the proximal corner touches
        for dl, dr in ((0.07, 0.07), (0.09, 0.06), (0.06, 0.1)):
            for fixed in (FIXED_LEFT, FIXED_RIGHT):
                th = closed_chain_angles(hand, dl, dr, w, fixed, chain, lengths, off)
                if th is None:
                    continue
                tl, tr = th
                if fixed == FIXED_LEFT:  # flat on the left pad: the right face's corner
                    corner = (dl + off) * _e(tl) + (fw + w) * _n("left", tl)
                    assert (corner - J) @ _e(tr) == pytest.approx(dr, abs=1e-9)
                    assert (corner - J) @ _n("right", tr) == pytest.approx(fw, abs=1e-9)
                else:  # flat on the right pad: the left face's corner
                    corner = J + (dr - off) * _e(tr) + (fw + w) * _n("right", tr)
                    assert corner @ _e(tl) == pytest.approx(dl, abs=1e-9)
                    assert corner @ _n("left", tl) == pytest.approx(fw, abs=1e-9)
                # the symmetric chain (offset 0) leaves that pad `off` away along it
                sym = closed_chain_angles(hand, dl, dr, w, fixed, chain, lengths, 0.0)
                assert sym != th
                checked += 1
    assert checked >= 12


def test_offset_zero_is_the_symmetric_chain():
    hand = load_hand()
    for fixed in (FIXED_LEFT, FIXED_RIGHT):
        want = finger_angles(hand, 0.08, 0.07, 0.03, fixed)
        assert want is not None
        assert closed_chain_angles(hand, 0.08, 0.07, 0.03, fixed, "reference", {}) == want
        # catalog rounding (1e-6 m) is no offset: the paper's hexagons keep their chain
        assert closed_chain_angles(hand, 0.08, 0.07, 0.03, fixed, "reference", {},
                                   2e-6) == want
    box = object_from_spec(bo.box_spec("b", 0.03, 0.04, 0.05))
    f = "1"
    o = box.opposite_face(f)
    assert o is not None
    u = np.cross(box.faces[f].normal, bo.AXIS)
    assert proximal_offset(box, f, o, u) == 0.0


def test_the_grasp_space_closes_the_chain_on_the_real_corner(tt):
    from vftwin.model.grasp import GraspSpace

    hand = load_hand()
    sp = GraspSpace(tt, hand)
    f, o, u, w = _grasps(tt)[0]
    gid = sp.grasp_id(f, u)
    off = sp.proximal_edge(gid, "right") - sp.proximal_edge(gid, "left")
    assert abs(off) > 1e-3
    for fixed in (FIXED_LEFT, FIXED_RIGHT):
        want = closed_chain_angles(hand, 0.07, 0.07, w, fixed, "reference", {}, off)
        assert want is not None
        assert sp.angles(gid, 0.07, 0.07, fixed, "reference") == want
