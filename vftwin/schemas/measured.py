"""Measured state (in vftwin-trial/1): the grasp as the twin, or a real robot's driver, sees it.

Per pad: the face it touches, the contact points and the pad's footprint on that face (face
frame, m), the finger's d and z, the face's tilt against the pad and the normal force; and the
object's pose in the hand frame.
"""


import math
from typing import Annotated, Any

from pydantic import Field, PrivateAttr

from vftwin.schemas.base import Label, Name, Point2, Record, integer, number

Newtons = number("N", lo=0.0, hi=1e6)
TiltDeg = number("deg", lo=0.0, hi=180.0)
SquareMetres = number("m^2", lo=0.0, hi=100.0)
RotationEntry = number("", lo=-1.0 - 1e-6, hi=1.0 + 1e-6)
# points per list (contact points, footprint): a pad's contact has a handful (PyBullet keeps at
# most 4 per pair; a footprint is the pad rectangle clipped to a face: the catalog's faces have
# at most 6 vertices). The bound is checked by the schema, before any geometry, and keeps a
# driver's report from costing seconds of it (issue 29: a 20,000-point footprint took 70-109 s
# and 6.4 GB in shapely).
MAX_POINTS = 256


class MeasuredFinger(Record):
    face: Label | None = Field(description="face the pad touches; null: no contact")
    normal_force: Newtons
    n_points: integer(lo=0, hi=10**6)  # type: ignore[valid-type]
    theta: number("rad", lo=-2 * math.pi, hi=2 * math.pi)  # type: ignore[valid-type]
    # signed: a face whose proximal edge slid behind the finger's joint has d < 0
    d: number("m", lo=-10.0, hi=10.0) | None = None  # type: ignore[valid-type]
    z: number("m", lo=-10.0, hi=10.0) | None = None  # type: ignore[valid-type]
    tilt_deg: TiltDeg | None = None
    points: list[Point2] | None = Field(None, max_length=MAX_POINTS,
                                        description="contact points, face frame, m")
    points_hull_area: SquareMetres | None = None
    footprint: list[Point2] | None = Field(None, max_length=MAX_POINTS,
                                           description="pad footprint, face frame, m")
    area: SquareMetres | None = None
    # the footprint and the contact points' hull as measured (shapely, face frame, unrounded):
    # the twin's metrics use them; they are not part of the file
    _footprint: Any = PrivateAttr(None)
    _hull: Any = PrivateAttr(None)

    @property
    def footprint_region(self) -> Any:
        return self._footprint

    @property
    def points_region(self) -> Any:
        return self._hull


class MeasuredFingers(Record):
    left: MeasuredFinger
    right: MeasuredFinger

    def side(self, side: str) -> "MeasuredFinger":
        return self.left if side == "left" else self.right


# A trial whose physics blew up can throw the object tens of metres (measured: 17 m in an
# atlas trial at a stiff pad setting): that is a measurement too, and the trial a drop.
FarMetres = number("m", lo=-1e6, hi=1e6)


class PoseInHand(Record):
    position: Annotated[list[FarMetres], Field(  # type: ignore[valid-type]
        min_length=3, max_length=3, description="object origin in the hand frame, m")]
    R: Annotated[list[Annotated[list[RotationEntry], Field(min_length=3, max_length=3)]],
                 Field(min_length=3, max_length=3, description="object-to-hand rotation")]


class MeasuredState(Record):
    fingers: MeasuredFingers
    object_in_hand: PoseInHand
    object: Name | None = Field(None, description="the object measured (its catalog name); "
                                "when given, a plan for another object refuses the state")
    object_digest: Annotated[str, Field(pattern=r"^[0-9a-f]{16}$")] | None = Field(
        None, description="the measured object's version (vftwin/model/identity.py); when "
        "given, a plan made for another version of it refuses the state")

    def lost_contact(self) -> str | None:
        """The first pad that touches nothing, or None."""
        return next((s for s in ("left", "right") if self.fingers.side(s).face is None), None)

    def public(self) -> dict[str, Any]:
        """The record as written to files (the measured keys only)."""
        return self.model_dump(mode="json", exclude_unset=True)
