"""The roll's outline has the object's faces, not the pieces a mesh slice cuts them into
(issue 28). A scanned hull's faces lie a few tenths of a degree from flat and its slice crosses
the triangles' edges inside them: before `merge_collinear`, `r009_scanned` of the seed-101
random atlas (here `tests/data/scanned_box`) had its 36.7 mm face cut into 13.3 and 23.4 mm
edges, the torque pad's pivot was the corner between them, 23 mm short of the face's distal
corner, and the ccw roll stalled 41 deg short of flat ("pads on faces 2/3, planned 1/3")."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vftwin.atlas.sampling import Lattice
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.objects import load_object_file
from vftwin.twin.rolling import OUTLINE_MIN_TURN, merge_collinear

SCANNED = Path(__file__).resolve().parents[1] / "data" / "scanned_box" / "object.json"


def test_points_on_a_face_line_are_merged_corners_and_roundings_kept() -> None:
    bend = 0.2 * OUTLINE_MIN_TURN  # a face 0.2 deg from flat, split in two
    mid = np.array([0.02 * math.cos(bend), 0.02 * math.sin(bend)])
    square = np.array([[0.0, 0.0], mid, [0.04, 0.0], [0.04, 0.04], [0.0, 0.04]])
    got = merge_collinear(square)
    assert len(got) == 4 and not any(np.allclose(p, mid) for p in got)
    # a rounded corner in six pieces of 15 deg each keeps every piece
    r, c = 0.003, np.array([0.037, 0.037])
    arc = [c + r * np.array([math.cos(a), math.sin(a)])
           for a in np.linspace(0.0, math.pi / 2, 7)]
    rounded = np.array([[0.0, 0.0], [0.04, 0.0], *arc, [0.0, 0.04]])
    assert len(merge_collinear(rounded)) == len(rounded)


def test_the_scanned_boxs_ccw_roll_lands_on_the_new_faces() -> None:
    from tests.atlas.agreement import in_twin

    lat = Lattice(load_object_file(SCANNED), load_hand("reference"))
    p = lat.problem
    gid = p.space.grasp_id("2", np.array([0.001860481, -0.999996724, -0.001758155]))
    s = GraspState(gid, 0.071782726, 0.11232392, -0.01)
    prim = next(x for x in lat.primitives if x.name == "rotate_ccw")
    why = lat.verdict(prim, s)[1]
    assert why is None  # the model allows it
    res, out = in_twin(lat, "rotate_ccw", s, why)
    assert out["twin"] == "success", out
    measured = res["steps"][0]["measured"]["fingers"]
    assert (measured["left"]["face"], measured["right"]["face"]) == ("1", "3")
