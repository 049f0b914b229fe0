"""Which faces and distal a start grasp may name, and the angle tolerance within which the
model takes faces as parallel (no hand needed): the first of the rules every reader of a start
applies (vftwin/model/start_checks.py), here below the grasp space and the object file so that
both use them (an object file's tasks are checked as it loads).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from vftwin.model.objects import ObjectModel

# Faces whose normals are within this angle of parallel (or of perpendicular) are treated as
# exactly so: a scan's faces tilted by a few tenths of a degree make one belt, one grasp per
# face and direction, not a new grasp (and a new lattice) after every rotation. Authoring
# makes nearly opposite faces exactly antiparallel (vftwin/authoring/hull.py, 3 degrees);
# this is the model's side of the same tolerance (docs/formats.md, "Lattice and tolerances").
FACE_ANGLE_TOL = math.radians(1.0)
SIN_TOL = math.sin(FACE_ANGLE_TOL)
COS_TOL = math.cos(FACE_ANGLE_TOL)


def opposite_within_tol(obj: ObjectModel, face: str) -> str | None:
    """The face opposite `face` as the grasp space finds it (GraspSpace.opposite): exactly
    antiparallel, else the nearest within FACE_ANGLE_TOL."""
    exact = obj.opposite_face(face)
    if exact is not None:
        return exact
    n = -obj.faces[face].normal
    best, fid = COS_TOL, None
    for f_id, f in obj.faces.items():
        c = float(f.normal @ n)
        if c > best:
            best, fid = c, f_id
    return fid


def start_face_reason(obj: ObjectModel, left_face: str, right_face: str | None,
                      distal: Sequence[float]) -> tuple[str, str] | None:
    """(field, reason) when these faces and distal make no grasp of `obj`, else None. The
    field is the start's key at fault: `left_face`, `right_face` or `distal`."""
    if left_face not in obj.faces:
        return "left_face", f"face {left_face!r} does not exist (faces: {', '.join(obj.faces)})"
    if right_face is not None and right_face not in obj.faces:
        return "right_face", (f"face {right_face!r} does not exist "
                              f"(faces: {', '.join(obj.faces)})")
    v = np.asarray(distal, dtype=float)
    n = float(np.linalg.norm(v)) if v.shape == (3,) and np.all(np.isfinite(v)) else 0.0
    if n < 1e-9:
        return "distal", "expected a non-zero direction (palm to fingertip, in the left face)"
    normal = obj.faces[left_face].normal
    off = float((v / n) @ normal)
    if abs(off) > SIN_TOL:
        along = " (it is along the face's normal)" if abs(off) > COS_TOL else ""
        return "distal", (
            f"distal {[round(float(x), 6) for x in v]} is not in the plane of face {left_face} "
            f"(normal {[round(float(x), 6) + 0.0 for x in normal]}){along}: it must be "
            "perpendicular to the normal (`vftwin objects show OBJECT --json` lists the "
            "directions)")
    opp = opposite_within_tol(obj, left_face)
    if opp is None:
        return "left_face", (f"face {left_face} has no parallel face with the opposing normal: "
                             "the two fingers cannot hold it there")
    if right_face is not None and right_face != opp:
        return "right_face", (f"right face {right_face} is not the face opposite left face "
                              f"{left_face} (that is face {opp})")
    return None
