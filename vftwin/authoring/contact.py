"""Start-grasp geometry: the pads' contact regions on their faces (docs/model.md, section 2)."""

from __future__ import annotations

import numpy as np
from shapely.geometry import Polygon

from vftwin.errors import InputError
from vftwin.model.geometry import Face, unit
from vftwin.model.hand import Hand, load_hand
from vftwin.model.objects import ObjectModel, StartGrasp

PERPENDICULAR_TOL = 1e-6  # |cos| between distal and the face normal


def hand_normal(obj: ObjectModel, start: StartGrasp) -> np.ndarray:
    return np.cross(unit(start.distal), obj.faces[start.left_face].normal)


def pad_contact(
    obj: ObjectModel, face: Face, start: StartGrasp, d: float, pads: Hand
) -> Polygon:
    """The pad rectangle on `face` intersected with it, in the face frame."""
    distal = unit(start.distal)
    nh = hand_normal(obj, start)
    s0 = float((face.vertices @ distal).min())  # the proximal edge
    t0 = float(obj.faces[start.left_face].centroid @ nh) + start.z
    base = face.normal * float(face.centroid @ face.normal)
    corners = []
    for s, t in (
        (s0 - d, t0 - pads.pad_height / 2),
        (s0 - d + pads.finger_length, t0 - pads.pad_height / 2),
        (s0 - d + pads.finger_length, t0 + pads.pad_height / 2),
        (s0 - d, t0 + pads.pad_height / 2),
    ):
        corners.append(base + s * distal + t * nh)
    rect = Polygon(face.to_2d(np.array(corners)))
    if not rect.exterior.is_ccw:
        rect = Polygon(list(rect.exterior.coords)[::-1])
    return rect.intersection(face.polygon)


def start_contacts(
    obj: ObjectModel, start: StartGrasp, hand_name: str = "reference"
) -> dict[str, Polygon]:
    """{'left': polygon on left_face, 'right': polygon on right_face} in their face frames."""
    pads = load_hand(hand_name)
    return {
        "left": pad_contact(obj, obj.faces[start.left_face], start, start.d_left, pads),
        "right": pad_contact(obj, obj.faces[start.right_face], start, start.d_right, pads),
    }


def check_start_geometry(obj: ObjectModel, start: StartGrasp, hand_name: str = "reference") -> None:
    """The checks that need only geometry; raises InputError with the reason."""
    for role, fid in (("left", start.left_face), ("right", start.right_face)):
        if fid not in obj.faces:
            raise InputError(f"{role} face {fid!r} does not exist (faces: {', '.join(obj.faces)})")
    left, right = obj.faces[start.left_face], obj.faces[start.right_face]
    if float(left.normal @ right.normal) > -1 + 1e-6:
        pairs = ", ".join(f"{a}-{b}" for a, b in obj.parallel_pairs())
        raise InputError(
            f"faces {start.left_face} and {start.right_face} are not parallel with opposing "
            f"normals; a grasp needs such a pair ({pairs or 'this object has none'})"
        )
    distal = np.asarray(start.distal, dtype=float)
    if np.linalg.norm(distal) < 1e-9:
        raise InputError("--distal must be a non-zero direction")
    c = abs(float(unit(distal) @ left.normal))
    if c > PERPENDICULAR_TOL:
        raise InputError(
            f"distal {tuple(float(x) for x in distal)} is not perpendicular to face "
            f"{start.left_face}'s normal {tuple(round(float(x), 6) for x in left.normal)}: it must "
            "lie in the face plane (`vftwin objects show OBJECT --json` lists the directions)"
        )
    pads = load_hand(hand_name)
    for role, d in (("left", start.d_left), ("right", start.d_right)):
        if not pads.d_in_range(d):
            raise InputError(
                f"--d-{role} {d} is outside the hand's range [{pads.d_min}, {pads.d_max}] m"
            )
    for role, poly in start_contacts(obj, start, hand_name).items():
        if poly.is_empty or poly.area <= 1e-10:
            raise InputError(
                f"the {role} pad does not touch its face at z = {start.z} m "
                f"(pad height {pads.pad_height} m)"
            )
