"""The rules every reader of a start grasp applies (issue 28): an object.json's tasks, `plan`,
`tasks add` and a plan file's start for `simulate` refuse the same starts with the same reason.

Two kinds of rule:

* **Faces and distal** (no hand needed; `start_face_reason`): the distal direction is non-zero
  and lies in the left face (within the model's FACE_ANGLE_TOL, as GraspSpace.grasp_id takes
  it); the left face has an opposite face and the right face is that one.
* **The pad's height** (`pad_height_reason`): along the hand normal the pad centre is at least
  half the pad height above the table (the pad's lower edge is not inside the table) and not
  above the object's top (more than half the pad past it). On an object shorter than the pad
  (along the hand normal) the pad cannot keep out of the table and on the object at once:
  there the lower bound is half the object's height, the pad centred on it (the paper's
  rectangular_prism_small/2: a 20 mm tall prism, a 30 mm pad at z = 0), and a pad reaching
  into the table must be centred on it (within CENTRED_TOL above the centre): between that
  and keeping out of the table the twin's start grasp lost a pad (r012_irregular_prism/1
  of the random atlas, seed 101: a 21.7 mm prism, pad centre 12.5 mm above the table).

A start measured on the hand (a closed-loop re-plan, Problem.start_measured) is where the
object is, and is not held to the pad-height rule.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vftwin.errors import InfeasibleError, InputError
from vftwin.model.face_rules import opposite_within_tol, start_face_reason  # noqa: F401
from vftwin.model.grasp import SIDES, GraspSpace
from vftwin.model.hand import Hand
from vftwin.model.objects import ObjectModel

HEIGHT_TOL = 1e-6  # m: a pad centre this close to a bound is on it (catalog rounding)
# m: on an object shorter than the pad, a pad reaching into the table holds only centred on
# the object, to within this above the centre. The twin's start grasp from the table, pads
# 30 mm tall (seed 0): on the paper's 20 mm rectangular_prism_small/2 it held at z = 0 to
# 1.5 mm above the centre and lost the right pad at 2 to 3 mm; on the random atlas's 21.7 mm
# r012_irregular_prism/1 it held at 0 to 1 mm and lost a pad at 1.5 to 2.5 mm; both held once
# the pad was within ~1 mm of the table or clear of it (the pad pressed into the table at one
# end only tilts the object on it while the fingers close).
CENTRED_TOL = 1e-3


def mm(x: float) -> str:
    return f"{x * 1e3:.1f} mm"


def pad_height_reason(space: GraspSpace, gid: int, z: float) -> str | None:
    """Why the pads at `z` on grasp `gid` cannot start there (the table, the object's top),
    or None."""
    g = space.grasps[gid]
    h = space.hand.pad_height
    t = g.t_centre + z
    above = t - g.t_min
    if g.height < h:
        need = g.height / 2
        why = (f"{mm(need)}, half this {mm(g.height)} tall object's height (a pad taller "
               f"than the object, {mm(h)}, is centred on it at the lowest)")
    else:
        need = h / 2
        why = f"{mm(need)}, half the pad height ({mm(h)})"
    if above < need - HEIGHT_TOL:
        return (f"the pads reach into the table: the pad centre is {mm(above)} above the "
                f"table (z = {z} m), less than {why}")
    if g.height < h and need + CENTRED_TOL + HEIGHT_TOL < above < h / 2 - HEIGHT_TOL:
        z_centred = round(z - (above - need), 6) + 0.0  # no "-0.0000"
        z_clear = z + (h / 2 - above)
        return (f"the pads reach into the table: the pad's lower edge is "
                f"{mm(h / 2 - above)} inside it (pad centre {mm(above)} above the table, "
                f"z = {z} m); on this {mm(g.height)} tall object, shorter than the {mm(h)} "
                f"pad, the pad is centred on it (z = {z_centred:.4f} m, up to "
                f"{mm(CENTRED_TOL)} above) or keeps out of the table (z >= {z_clear:.4f} m)")
    if t > g.t_max + HEIGHT_TOL:
        return (f"the pads are past the object's top: the pad centre is {mm(above)} above the "
                f"table (z = {z} m), above the top of this {mm(g.height)} tall object")
    return None


def check_plan_start(obj: ObjectModel, hand: Hand, left_face: str, right_face: str,
                     distal: Sequence[float], d: dict[str, float], z: float,
                     where: str) -> None:
    """A plan file's start grasp, as `simulate` reads it: InputError for values no start can
    have (a zero distal, one off the face, faces that are not opposite, d <= 0),
    InfeasibleError for a start this hand cannot hold (d outside its range, the pad in the
    table or past the top, a pad off its face)."""
    bad = start_face_reason(obj, left_face, right_face, distal)
    if bad is not None:
        raise InputError(f"start grasp: {bad[1]}", f"{where}.{bad[0]}")
    for side in SIDES:
        if not d[side] > 0:
            raise InputError(f"start grasp: expected d_{side} > 0 m, got {d[side]} m",
                             f"{where}.d_{side}")
        if not hand.d_in_range(d[side]):
            raise InfeasibleError(
                f"start grasp: d_{side} = {d[side]:.4f} m is outside the hand's range "
                f"[{hand.d_min}, {hand.d_max}] m", f"{where}.d_{side}")
    space = GraspSpace(obj, hand)
    gid = space.grasp_id(left_face, np.asarray(distal, dtype=float))
    for side in SIDES:
        c = space.contact(gid, side, float(d[side]), float(z))
        if c.area <= 0:
            raise InfeasibleError(
                f"start grasp: the {side} pad does not touch face {c.face} (z = {z} m)",
                f"{where}.z")
    why = pad_height_reason(space, gid, float(z))
    if why is not None:
        raise InfeasibleError(f"start grasp: {why}", f"{where}.z")
