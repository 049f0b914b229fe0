"""Grasps of a convex object by the two-finger hand, grasp states and their contact regions.

A *grasp* is the object's orientation in the hand: the face each pad touches, the distal
direction (palm to fingertip) and the hand normal, all in the object frame. A *grasp state*
adds the finger offsets `d_left`, `d_right` and the pad elevation `z` (MODEL.md §2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from shapely import Polygon, box
from shapely.affinity import affine_transform

from vftwin.errors import InfeasibleError
from vftwin.model.geometry import key, rotation_about, unit
from vftwin.model.hand import Hand
from vftwin.model.objects import ObjectModel, StartGrasp

LEFT, RIGHT = "left", "right"
SIDES = (LEFT, RIGHT)
ND = 9  # state values are rounded to 1e-9 m so equal states hash equal


def rnd(x: float) -> float:
    return round(float(x), ND) + 0.0


@dataclass(frozen=True, slots=True)
class GraspState:
    grasp: int  # index into GraspSpace.grasps
    d_left: float
    d_right: float
    z: float

    def d(self, side: str) -> float:
        return self.d_left if side == LEFT else self.d_right


@dataclass(frozen=True, eq=False)
class Grasp:
    id: int
    left_face: str
    right_face: str
    distal: np.ndarray  # object frame
    normal_h: np.ndarray  # object frame, distal x normal(left face)
    width: float  # between the contacted faces
    t_centre: float  # left face centroid along normal_h
    t_min: float  # object extent along normal_h
    t_max: float

    def face(self, side: str) -> str:
        return self.left_face if side == LEFT else self.right_face

    @property
    def height(self) -> float:
        return self.t_max - self.t_min

    def describe(self) -> dict:
        return {
            "left_face": self.left_face,
            "right_face": self.right_face,
            "distal": [rnd(x) for x in self.distal],
            "hand_normal": [rnd(x) for x in self.normal_h],
            "width": rnd(self.width),
        }


@dataclass(frozen=True, eq=False)
class Contact:
    face: str
    polygon: Polygon  # face frame; empty if the pad misses the face
    area: float

    def coords(self) -> list[list[float]]:
        if self.polygon.is_empty:
            return []
        return [[rnd(x), rnd(y)] for x, y in self.polygon.exterior.coords[:-1]]


class GraspSpace:
    """Every grasp of one object by one hand, created on demand, with cached geometry."""

    def __init__(self, obj: ObjectModel, hand: Hand) -> None:
        self.obj = obj
        self.hand = hand
        self.grasps: list[Grasp] = []
        self._index: dict[tuple, int] = {}
        self.contact = lru_cache(maxsize=None)(self._contact)
        self.rotation = lru_cache(maxsize=None)(self._rotation)
        self.pivoted = lru_cache(maxsize=None)(self._pivoted)

    # -- grasps ---------------------------------------------------------------------------
    def grasp_id(self, left_face: str, distal: np.ndarray | tuple) -> int:
        u = unit(distal)
        k = (left_face, key(u))
        if k in self._index:
            return self._index[k]
        obj = self.obj
        where = f"grasp on face {left_face} of {obj.name}"
        if left_face not in obj.faces:
            raise InfeasibleError(f"face {left_face!r} does not exist", where)
        fl = obj.faces[left_face]
        if abs(float(u @ fl.normal)) > 1e-6:
            raise InfeasibleError(
                "the distal direction must lie in the contacted face (perpendicular to its normal)",
                where,
            )
        right = obj.opposite_face(left_face)
        if right is None:
            raise InfeasibleError(
                "no parallel face with the opposing normal: this hand cannot grasp it there", where
            )
        fr = obj.faces[right]
        nh = np.cross(u, fl.normal)
        tmin, tmax = obj.extent(nh)
        g = Grasp(
            id=len(self.grasps),
            left_face=left_face,
            right_face=right,
            distal=u,
            normal_h=nh,
            width=float((fl.centroid - fr.centroid) @ fl.normal),
            t_centre=float(fl.centroid @ nh),
            t_min=tmin,
            t_max=tmax,
        )
        self.grasps.append(g)
        self._index[k] = g.id
        return g.id

    def start_state(self, start: StartGrasp) -> GraspState:
        gid = self.grasp_id(start.left_face, np.array(start.distal))
        g = self.grasps[gid]
        if start.right_face != g.right_face:
            raise InfeasibleError(
                f"right face {start.right_face} is not the face opposite left face "
                f"{start.left_face} (that is face {g.right_face})"
            )
        return GraspState(gid, rnd(start.d_left), rnd(start.d_right), rnd(start.z))

    # -- contact regions ------------------------------------------------------------------
    def proximal_edge(self, gid: int, side: str) -> float:
        g = self.grasps[gid]
        return self.obj.faces[g.face(side)].extent(g.distal)[0]

    def pad_polygon(self, gid: int, side: str, d: float, z: float) -> Polygon:
        """The pad rectangle drawn on the contacted face's plane, in the face frame."""
        g = self.grasps[gid]
        face = self.obj.faces[g.face(side)]
        s0 = face.extent(g.distal)[0]
        L, h = self.hand.finger_length, self.hand.pad_height
        t = g.t_centre + z
        rect = box(s0 - d, t - h / 2, s0 - d + L, t + h / 2)  # (s, t) coordinates
        # (s, t) -> face frame: a = (s - s_c) u.U + (t - t_c) n.U, b likewise with V
        sc, tc = float(face.centroid @ g.distal), float(face.centroid @ g.normal_h)
        uU, nU = float(g.distal @ face.u_axis), float(g.normal_h @ face.u_axis)
        uV, nV = float(g.distal @ face.v_axis), float(g.normal_h @ face.v_axis)
        return affine_transform(rect, [uU, nU, uV, nV, -sc * uU - tc * nU, -sc * uV - tc * nV])

    def _contact(self, gid: int, side: str, d: float, z: float) -> Contact:
        g = self.grasps[gid]
        face = self.obj.faces[g.face(side)]
        poly = self.pad_polygon(gid, side, d, z).intersection(face.polygon)
        if not isinstance(poly, Polygon):
            poly = Polygon()
        else:
            poly = poly.normalize() if not poly.is_empty else poly
            if not poly.is_empty and not poly.exterior.is_ccw:
                poly = Polygon(list(poly.exterior.coords)[::-1])
        return Contact(g.face(side), poly, float(poly.area))

    def contacts(self, s: GraspState) -> tuple[Contact, Contact]:
        return (self.contact(s.grasp, LEFT, s.d_left, s.z), self.contact(s.grasp, RIGHT, s.d_right, s.z))

    # -- rotations about the hand normal --------------------------------------------------
    def _rotation(self, gid: int, ccw: bool) -> tuple[int, float, float] | None:
        """(new grasp, angle, new face length along distal) of an in-hand rotation.

        ccw turns the object right-handedly about the hand normal; in the object frame the
        hand turns the other way, so the left pad reaches the neighbour on the distal side of
        its face (cw: the proximal side). The angle is the cross-section's exterior angle.
        """
        g = self.grasps[gid]
        nl = self.obj.faces[g.left_face].normal
        sign = -1.0 if ccw else 1.0
        best: tuple[float, str] | None = None
        for fid, f in self.obj.faces.items():
            if fid == g.left_face or abs(float(f.normal @ g.normal_h)) > 1e-6:
                continue
            # signed angle from nl to f.normal about normal_h
            ang = math.atan2(float(np.cross(nl, f.normal) @ g.normal_h), float(nl @ f.normal))
            a = sign * ang
            if a > 1e-6 and (best is None or a < best[0]):
                best = (a, fid)
        if best is None:
            return None
        alpha, _ = best
        R = rotation_about(g.normal_h, sign * alpha)
        new_distal = R @ g.distal
        new_left = self.obj.face_with_normal(R @ nl)
        if new_left is None or self.obj.opposite_face(new_left) is None:
            return None
        ngid = self.grasp_id(new_left, new_distal)
        lo, hi = self.obj.faces[new_left].extent(self.grasps[ngid].distal)
        return ngid, alpha, hi - lo

    # -- pivoting about the contact normal ------------------------------------------------
    def pivot_angle(self, gid: int) -> float | None:
        """The exterior angle of the contacted face's corner at its proximal bottom
        (MODEL.md: the angle between adjacent edges of the face, 90 degrees on rectangles):
        the object turns about the contact normal until the next edge of that face's outline
        rests on the table."""
        g = self.grasps[gid]
        face = self.obj.faces[g.left_face]
        v = face.vertices
        t = v @ g.normal_h
        s = v @ g.distal
        low = np.flatnonzero(t <= t.min() + 1e-9)
        i = int(low[np.argmin(s[low])])
        n = len(v)
        a, b = v[(i - 1) % n] - v[i], v[(i + 1) % n] - v[i]
        interior = math.acos(float(np.clip(unit(a) @ unit(b), -1.0, 1.0)))
        ext = math.pi - interior
        return ext if ext > 1e-6 else None

    def _pivoted(self, s: GraspState) -> tuple[GraspState, float] | None:
        """The state after pivoting: the object turns about the contact normal through the
        left contact region's centre so that its proximal side goes down onto the table
        (its top tips toward the palm); the pads' rectangles turn with it and `d`, `z` are
        re-derived from the turned rectangles."""
        alpha = self.pivot_angle(s.grasp)
        if alpha is None:
            return None
        g = self.grasps[s.grasp]
        cl = self.contact(s.grasp, LEFT, s.d_left, s.z)
        if cl.area <= 0:
            return None
        fl = self.obj.faces[g.left_face]
        c3 = fl.to_3d(np.array([cl.polygon.centroid.coords[0]]))[0]
        nl = fl.normal
        R = rotation_about(nl, alpha)  # hand axes and pads, in the object frame
        new_u, new_n = R @ g.distal, R @ g.normal_h
        ngid = self.grasp_id(g.left_face, new_u)
        ng = self.grasps[ngid]
        L = self.hand.finger_length
        out = {}
        for side in SIDES:
            face = self.obj.faces[g.face(side)]
            s0 = face.extent(g.distal)[0]
            d = s.d(side)
            t = g.t_centre + s.z
            off = float((face.centroid - fl.centroid) @ nl)  # this face's plane offset
            joint = s0 - d  # joint end of the pad, along distal
            p_joint = self._plane_point(g, face, joint, t)
            p_centre = self._plane_point(g, face, joint + L / 2, t)
            axis_pt = c3 + off * nl
            pj = axis_pt + R @ (p_joint - axis_pt)
            pc = axis_pt + R @ (p_centre - axis_pt)
            ns0 = face.extent(new_u)[0]
            out[side] = (ns0 - float(pj @ new_u), float(pc @ new_n))
        z = out[LEFT][1] - ng.t_centre
        return GraspState(ngid, rnd(out[LEFT][0]), rnd(out[RIGHT][0]), rnd(z)), alpha

    @staticmethod
    def _plane_point(g: Grasp, face, s: float, t: float) -> np.ndarray:
        """The point of `face`'s plane with distal coordinate s and normal_h coordinate t."""
        base = face.centroid
        return (
            base
            + (s - float(base @ g.distal)) * g.distal
            + (t - float(base @ g.normal_h)) * g.normal_h
        )
