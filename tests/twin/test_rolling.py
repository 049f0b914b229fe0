"""The rolling path of an in-hand rotation (vftwin/twin/rolling.py), from model grasps.

Pins what the four-bar linkage (object rolling about one corner on each pad, both pads
sticking) says about the paper objects' rotations, independent of the simulation:
  * where both pivots are the same distance apart as the faces' lengths (square, regular
    hexagon side faces), the path ends at the planner's own post-rotation finger angles;
  * on rectangles, the torque pad's corner stays where it is on that pad, so the grasp ends
    elsewhere than the plan's `d_right += l_new` (by l_old - l_new);
  * the angle between the pivot line and the pad normal at the start is atan(l / w): above
    45 degrees (small, large rectangular prisms) rolling cannot start at mu = 1;
  * the small prism's path needs the left finger beyond its joint limit.
"""

from __future__ import annotations

import math

import pytest

from tests.twin.handplans import HAND, load_spec, snapshot
from vftwin.model.hand import Hand
from vftwin.model.objects import object_from_spec
from vftwin.schemas.plan import Snapshot
from vftwin.twin.grasp_frames import object_in_hand
from vftwin.twin.rolling import cross_section, roll_path

H = Hand.from_spec(HAND)
CW = [
    # object, grasp before the planner's rotate_cw, new left face, cone angle (deg),
    # rolling end angles (left, right), the plan's end angles (left)
    ("square_prism", ("4", "2", (0, 1, 0), 0.105, 0.095), "1", 45.0, (2.317, 2.235), 2.320),
    ("rectangular_prism_small", ("1", "3", (-1, 0, 0), 0.1, 0.1), "2", 56.3, (2.552, 2.371),
     2.321),
    ("rectangular_prism_large", ("4", "2", (0, 1, 0), 0.12, 0.08), "1", 53.1, (2.120, 1.965),
     1.929),
    ("rectangular_prism_curved", ("4", "2", (0, 1, 0), 0.11, 0.09), "1", 33.7, (2.090, 2.109),
     2.314),
    ("hexagonal_prism_tall", ("1", "4", (-1, 0, 0), 0.1, 0.1), "2", 30.0, (2.321, 2.149), 2.319),
    ("hexagonal_prism_short", ("1", "4", (0, 0, -1), 0.115, 0.085), "7", 40.9, (2.212, 2.109),
     2.305),
]


def _path(name: str, grasp: tuple, new_face: str):
    lf, rf, distal, dl, dr = grasp
    obj = object_from_spec(load_spec(name))
    st = {"left_face": lf, "right_face": rf, "distal": [float(x) for x in distal],
          "d_left": dl, "d_right": dr, "z": 0.0}
    snap = snapshot(obj, st, [])
    oh = object_in_hand(obj, Snapshot.model_validate(snap), H, align="left")
    sec = cross_section(obj.vertices - obj.centroid, oh)
    return roll_path(H, sec, snap["finger_angles"], False, oh.R @ obj.faces[new_face].normal)


@pytest.mark.parametrize("name,grasp,new_face,cone,end,plan_end", CW)
def test_rotate_cw_path(name, grasp, new_face, cone, end, plan_end) -> None:
    p = _path(name, grasp, new_face)
    assert p is not None
    assert p.position == "left" and p.torque == "right"
    assert p.cone_angle_deg == pytest.approx(cone, abs=0.1)
    assert math.degrees(p.psi_end) == pytest.approx(60.0 if "hex" in name and new_face != "7"
                                                    else 90.0, abs=0.1)
    assert p.theta_position[-1] == pytest.approx(end[0], abs=2e-3)
    assert p.theta_torque[-1] == pytest.approx(end[1], abs=2e-3)
    # the linkage's own closure: the left angle rises monotonically along the path
    assert all(b > a for a, b in zip(p.theta_position, p.theta_position[1:], strict=False))
    if name in ("square_prism", "hexagonal_prism_tall"):  # equal faces: the plan's end
        assert p.theta_position[-1] == pytest.approx(plan_end, abs=5e-3)
    else:  # the model and the rolling disagree (reported, not hidden)
        assert abs(p.theta_position[-1] - plan_end) > 0.05
    friction_ok = math.tan(math.radians(cone)) <= 1.0 + 1e-3
    assert friction_ok == (name not in ("rectangular_prism_small", "rectangular_prism_large"))


def test_small_prism_rolling_needs_the_left_finger_past_its_limit() -> None:
    p = _path("rectangular_prism_small", CW[1][1], "2")
    assert p.theta_position[-1] > HAND["theta_left_max"] + 0.15
    assert p.lever_torque == pytest.approx(HAND["finger_length"], abs=1e-3)  # at the tip
