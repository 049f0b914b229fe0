"""Grasps of a convex object by the two-finger hand, grasp states and their contact regions.

A *grasp* is the object's orientation in the hand: the face each pad touches, the distal
direction (palm to fingertip) and the hand normal, all in the object frame. A *grasp state*
adds the finger offsets `d_left`, `d_right` and the pad elevation `z` (MODEL.md §2).
"""

from __future__ import annotations

import math
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache, partial
from typing import NamedTuple

import numpy as np
import shapely
from shapely import Polygon, box
from shapely.affinity import affine_transform

from vftwin.errors import InfeasibleError
from vftwin.model.face_rules import COS_TOL, FACE_ANGLE_TOL, SIN_TOL  # noqa: F401 (re-exported)
from vftwin.model.geometry import key, rotation_about, unit
from vftwin.model.hand import Hand
from vftwin.model.kinematics import FIXED_LEFT, FIXED_RIGHT, closed_chain_angles
from vftwin.model.objects import ObjectModel, StartGrasp
from vftwin.model.tables import DL, DL_Z, MISSING, SIDE_D_Z, Table

LEFT, RIGHT = "left", "right"
SIDES = (LEFT, RIGHT)
ND = 9  # state values are rounded to 1e-9 m so equal states hash equal
ROLL_CORNER_TOL = 2e-4  # m: a rolling corner this close to a face's plane is on that face


def memo(data: Table, fn: Callable, on_miss: Callable[[], None] | None = None) -> Callable:
    """`fn` cached in `data` (a Table of plain data, which the disk cache stores:
    vftwin/planner/disk_cache.py) behind a C-speed lru_cache for the hits."""

    def fill(*k):
        v = data[k]
        if v is MISSING:
            v = data.put(k, fn(*k))
            if on_miss is not None:
                on_miss()
        return v

    return lru_cache(maxsize=None)(fill)


_RND: dict[float, float] = {}  # rnd's answers (round with digits formats and parses a string)
MEMO_MAX = 1 << 16  # entries kept in such a memo of a pure function (then started again)


def rnd(x: float) -> float:
    if type(x) is float:
        r = _RND.get(x)
        if r is None:
            if len(_RND) >= MEMO_MAX:
                _RND.clear()
            r = _RND[x] = round(x, ND) + 0.0
        return r
    return round(float(x), ND) + 0.0


@dataclass(frozen=True, slots=True)
class GraspState:
    grasp: int  # index into GraspSpace.grasps
    d_left: float
    d_right: float
    z: float

    def d(self, side: str) -> float:
        return self.d_left if side == LEFT else self.d_right

    def __reduce__(self) -> tuple:  # pickled (process pools) as its four values
        return GraspState, (self.grasp, self.d_left, self.d_right, self.z)


@dataclass(frozen=True, slots=True)
class PalmState(GraspState):
    """A grasp state of a hand whose palm is actuated (the hand file's palm_actuation): the
    palm width (m) is part of the state. A fixed palm's states stay `GraspState`s."""

    palm: float = 0.0  # m, between the two finger joint axes

    def __reduce__(self) -> tuple:
        return PalmState, (self.grasp, self.d_left, self.d_right, self.z, self.palm)


def with_palm(s: GraspState, palm: float) -> PalmState:
    """`s` with the palm at `palm` (m)."""
    return PalmState(s.grasp, s.d_left, s.d_right, s.z, palm)


# what a grasp space at another palm width shares with its own (nothing here depends on the
# palm width: grasps, contacts, rotations, pivots, rolling shifts); the angles do
PALM_FREE = ("obj", "token", "grasps", "_index", "_by_face", "_proximal", "_pivot_consts",
             "_face_box", "_tables", "_roll_shift", "_roll_pivots", "_disk_contact",
             "_disk_pivoted", "contact", "rotation", "pivoted")


def sliding_lengths(obj: ObjectModel, left_face: str, right_face: str,
                    distal: np.ndarray | tuple) -> dict[str, float]:
    """For each closed chain (`fixed`), the length along `distal` of the face on the pad the
    object is not flat on (the `touching` rule's `lengths`)."""
    out = {}
    for fixed, face in ((FIXED_LEFT, right_face), (FIXED_RIGHT, left_face)):
        lo, hi = obj.faces[face].extent(np.asarray(distal, dtype=float))
        out[fixed] = hi - lo
    return out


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


class Contact:
    """A pad's contact region on its face: area always, polygon (face frame) on demand.

    On faces that are rectangles in the hand's axes (distal, hand normal) the region is a
    box in those axes (`st_box`), computed without any polygon clipping."""

    __slots__ = ("face", "area", "st_box", "_polygon", "_make")

    def __init__(
        self,
        face: str,
        area: float,
        polygon: Polygon | None = None,
        st_box: tuple[float, float, float, float] | None = None,
        make: Callable[[], Polygon] | None = None,
    ) -> None:
        self.face = face
        self.area = area
        self.st_box = st_box
        self._polygon = polygon
        self._make = make

    @property
    def polygon(self) -> Polygon:
        if self._polygon is None:
            self._polygon = self._make() if self._make else Polygon()
        return self._polygon

    def coords(self) -> list[list[float]]:
        if self.area <= 0 or self.polygon.is_empty:
            return []
        return [[rnd(x), rnd(y)] for x, y in self.polygon.exterior.coords[:-1]]


def st_rectangle(pts_st: np.ndarray) -> tuple[float, float, float, float] | None:
    """(s0, t0, s1, t1) if the polygon is a rectangle aligned with the (s, t) axes."""
    if len(pts_st) != 4:
        return None
    for i in range(4):
        e = pts_st[(i + 1) % 4] - pts_st[i]
        if abs(e[0]) > 1e-9 and abs(e[1]) > 1e-9:
            return None
    lo, hi = pts_st.min(axis=0), pts_st.max(axis=0)
    return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


class Rotation(NamedTuple):
    """An in-hand rotation of a grasp (GraspSpace.rotation)."""

    grasp: int  # the grasp after it
    angle: float  # rad, the cross-section's exterior angle
    length: float  # m, the new left face's length along distal


class PivotFrame(NamedTuple):
    """Per-grasp constants of a pivot (GraspSpace._pivot_frame)."""

    angle: float  # rad
    cos: float
    sin: float
    grasp: int  # the grasp after it
    proximal: dict[str, float]  # m: each face's proximal edge along distal, before
    new_proximal: dict[str, float]  # m: the same after
    new_t_centre: float  # m


class GraspSpace:
    """Every grasp of one object by one hand, created on demand, with cached geometry."""

    def __init__(self, obj: ObjectModel, hand: Hand) -> None:
        self.obj = obj
        self.hand = hand
        # names this space's grasp numbering, which depends on the order grasps were met:
        # tables keyed by grasp id (a task's goal tables, heuristics) are valid with it only
        self.token = uuid.uuid4().hex
        self.grasps: list[Grasp] = []
        self._index: dict[tuple, int] = {}
        self._by_face: dict[str, list[int]] = {}
        # tables keyed by grasp (vftwin/model/tables.py): the disk cache reads them per grasp
        self._angles = Table(cells=DL)  # (gid, d_left, d_right, fixed, chain) -> angles
        self._proximal: dict[tuple[int, str], float] = {}
        self._pivot_consts: dict[int, tuple | None] = {}
        self._face_box: dict[tuple[int, str], tuple[float, float, float, float] | None] = {}
        self._tables: dict[str, Table] = {"contact": Table(), "rotation": Table(),
                                          "pivoted": Table()}
        self._roll_shift: dict[tuple[int, bool], tuple[float, float] | None] = {}
        self._roll_pivots: dict[tuple[int, bool], tuple[np.ndarray, np.ndarray]] = {}
        # contacts and pivot landings as plain tuples, the disk cache's form of them
        self._disk_contact = Table(cells=SIDE_D_Z)  # (gid, side, d, z) -> (face, area, box, wkb)
        self._disk_pivoted = Table(cells=DL_Z)  # (gid, d_left, d_right, z) -> landing
        self._memos()

    def _memos(self) -> None:
        self.misses = 0  # table entries computed since this space was made or loaded
        t = self._tables
        self.contact = memo(t["contact"], self._contact_or_disk)
        self.rotation = memo(t["rotation"], self._rotation, self._missed)
        self.pivoted = memo(t["pivoted"], self._pivoted_or_disk)

    def at_palm(self, width: float) -> GraspSpace:
        """This space for the hand with its palm at `width` (m): the same grasps (numbered
        alike), contacts, rotations and pivots, its own finger angles (kinematics.py reads
        `hand.palm_width`) and no table a constraint stored on this space (they may depend on
        the width)."""
        if width == self.hand.palm_width:
            return self
        views = self.__dict__.setdefault("_palm_views", {})
        v = views.get(width)
        if v is None:
            v = object.__new__(GraspSpace)
            v.__dict__.update({k: self.__dict__[k] for k in PALM_FREE})
            v.hand = self.hand.with_palm(width)
            v._angles = Table(cells=DL)
            v.misses = 0  # (the shared memos count their misses on the space above)
            v.__dict__["_palm_views"] = views
            views[width] = v
        return v

    def _missed(self) -> None:
        self.misses += 1

    # the disk cache (vftwin/planner/disk_cache.py) stores contacts and pivots as plain
    # tuples, turned back into objects when a plan first asks for them (most never are)
    def _contact_or_disk(self, gid: int, side: str, d: float, z: float) -> Contact:
        raw = self._disk_contact.take((gid, side, d, z))
        if raw is MISSING:
            self.misses += 1
            self._disk_contact.dirty.add(gid)
            return self._contact(gid, side, d, z)
        face, area, b, wkb = raw
        if b is not None:
            return Contact(face, area, st_box=b, make=partial(self._box_poly, gid, side, b))
        return Contact(face, area, shapely.from_wkb(wkb) if wkb is not None else Polygon())

    def _pivoted_or_disk(self, s: GraspState) -> tuple[GraspState, float] | None:
        raw = self._disk_pivoted.take((s.grasp, s.d_left, s.d_right, s.z))
        if raw is not MISSING:
            return None if raw is None else (GraspState(*raw[:4]), raw[4])
        self.misses += 1
        self._disk_pivoted.dirty.add(s.grasp)
        return self._pivoted(s)

    def __getstate__(self) -> dict:
        """For the disk cache: everything but the lru_cache wrappers (rebuilt on loading),
        contacts and pivots as plain tuples (the entries loaded from disk and never used
        included), in tables that share the live ones' bookkeeping (Table.derive)."""
        st = {k: v for k, v in self.__dict__.items()
              if k not in ("contact", "rotation", "pivoted", "misses", "_tables",
                           "_disk_contact", "_disk_pivoted", "_palm_views")}
        contact = dict(self._disk_contact)
        for k, c in self._tables["contact"].items():
            if c.st_box is not None:
                contact[k] = (c.face, c.area, c.st_box, None)
            else:
                poly = c.polygon
                contact[k] = (c.face, c.area, None, None if poly.is_empty else poly.wkb)
        pivoted = dict(self._disk_pivoted)
        for (s,), r in self._tables["pivoted"].items():
            pivoted[(s.grasp, s.d_left, s.d_right, s.z)] = (
                None if r is None else (r[0].grasp, r[0].d_left, r[0].d_right, r[0].z, r[1]))
        st["_rotations"] = dict(self._tables["rotation"])
        st["_disk_contact"] = self._disk_contact.derive(contact)
        st["_disk_pivoted"] = self._disk_pivoted.derive(pivoted)
        return st

    def __setstate__(self, state: dict) -> None:
        rotations = state.pop("_rotations", None) or {}
        self.__dict__.update(state)
        self._tables = {"contact": Table(), "rotation": Table(rotations), "pivoted": Table()}
        self.__dict__.setdefault("_roll_shift", {})  # a cache written before it existed
        self.__dict__.setdefault("_roll_pivots", {})
        self.__dict__.setdefault("token", uuid.uuid4().hex)
        self._memos()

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
        off = float(u @ fl.normal)
        if abs(off) > SIN_TOL:
            raise InfeasibleError(
                "the distal direction must lie in the contacted face (perpendicular to its normal)",
                where,
            )
        if abs(off) > 1e-12:
            u = unit(u - off * fl.normal)  # within FACE_ANGLE_TOL: projected into the face
        # a direction of the face's own (along an edge or across one) within FACE_ANGLE_TOL
        # is that direction: otherwise which of two nearly equal distals became the grasp
        # depended on which was asked for first, and a grasp space cached on disk after a
        # measured distal (0.018 deg off, a closed-loop re-plan) gave later plans that distal
        u = face_direction(fl.normal, fl.vertices, u)
        for other in self._by_face.get(left_face, ()):
            if float(self.grasps[other].distal @ u) > COS_TOL:
                self._index[k] = other  # the same grasp up to the model's angle tolerance
                return other
        right = self.opposite(left_face)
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
        self._index[(left_face, key(u))] = g.id
        self._by_face.setdefault(left_face, []).append(g.id)
        return g.id

    def opposite(self, face_id: str) -> str | None:
        """The face opposite `face_id` (normals antiparallel within FACE_ANGLE_TOL)."""
        exact = self.obj.opposite_face(face_id)
        if exact is not None:
            return exact
        return self.face_near(-self.obj.faces[face_id].normal)

    def face_near(self, normal: np.ndarray) -> str | None:
        """The face whose outward normal is closest to `normal`, within FACE_ANGLE_TOL."""
        best, fid = COS_TOL, None
        for f_id, f in self.obj.faces.items():
            c = float(f.normal @ normal)
            if c > best:
                best, fid = c, f_id
        return fid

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
        k = (gid, side)
        e = self._proximal.get(k)
        if e is None:
            g = self.grasps[gid]
            e = self._proximal[k] = self.obj.faces[g.face(side)].extent(g.distal)[0]
        return e

    def pad_polygon(self, gid: int, side: str, d: float, z: float) -> Polygon:
        """The pad rectangle drawn on the contacted face's plane, in the face frame."""
        g = self.grasps[gid]
        face = self.obj.faces[g.face(side)]
        s0 = face.extent(g.distal)[0]
        L, h = self.hand.finger_length, self.hand.pad_height
        t = g.t_centre + z
        return self._face_poly(gid, side, box(s0 - d, t - h / 2, s0 - d + L, t + h / 2))

    def st_box_of(self, gid: int, pts3: np.ndarray) -> tuple[float, float, float, float] | None:
        """The points as an (s, t) box in grasp `gid`'s hand axes, or None if they are not one."""
        g = self.grasps[gid]
        return st_rectangle(np.column_stack([pts3 @ g.distal, pts3 @ g.normal_h]))

    def face_st_box(self, gid: int, side: str) -> tuple[float, float, float, float] | None:
        """The contacted face as a box in the hand's (s, t) axes, or None if it is not one.

        A quadrilateral whose edges are within FACE_ANGLE_TOL of those axes (a scanned box's
        face) counts as its largest inscribed axis-aligned rectangle: the contact is the pad
        box clipped to it (at most the tilt times the edge length, ~0.07 mm on a 40 mm face
        tilted 0.1 degrees, inside the true face), and every bound on rectangles applies."""
        k = (gid, side)
        if k not in self._face_box:
            g = self.grasps[gid]
            verts = self.obj.faces[g.face(side)].vertices
            fb = self.st_box_of(gid, verts)
            if fb is None:
                fb = self._nearly_st_box(np.column_stack([verts @ g.distal, verts @ g.normal_h]))
            self._face_box[k] = fb
        return self._face_box[k]

    @staticmethod
    def _nearly_st_box(pts: np.ndarray) -> tuple[float, float, float, float] | None:
        if len(pts) != 4:
            return None
        for i in range(4):
            e = pts[(i + 1) % 4] - pts[i]
            n = float(np.hypot(*e))
            if n <= 0 or min(abs(e[0]), abs(e[1])) > SIN_TOL * n:
                return None
        s, t = np.sort(pts[:, 0]), np.sort(pts[:, 1])
        inner = (float(s[1]), float(t[1]), float(s[2]), float(t[2]))
        if inner[2] - inner[0] <= 1e-9 or inner[3] - inner[1] <= 1e-9:
            return None
        quad = Polygon(pts)
        if not quad.buffer(1e-12).contains(box(*inner)):
            return None
        return inner

    def _contact(self, gid: int, side: str, d: float, z: float) -> Contact:
        g = self.grasps[gid]
        face = self.obj.faces[g.face(side)]
        fb = self.face_st_box(gid, side)
        if fb is not None:
            L, h = self.hand.finger_length, self.hand.pad_height
            s0, t = self.proximal_edge(gid, side), g.t_centre + z  # d counts from the face
            b = (
                max(s0 - d, fb[0]),
                max(t - h / 2, fb[1]),
                min(s0 - d + L, fb[2]),
                min(t + h / 2, fb[3]),
            )
            ds, dt = b[2] - b[0], b[3] - b[1]
            if ds <= 1e-12 or dt <= 1e-12:
                return Contact(g.face(side), 0.0, Polygon(), st_box=None)
            return Contact(
                g.face(side), ds * dt, st_box=b, make=partial(self._box_poly, gid, side, b)
            )
        poly = self.pad_polygon(gid, side, d, z).intersection(face.polygon)
        if not isinstance(poly, Polygon):
            poly = Polygon()
        else:
            poly = poly.normalize() if not poly.is_empty else poly
            if not poly.is_empty and not poly.exterior.is_ccw:
                poly = Polygon(list(poly.exterior.coords)[::-1])
        return Contact(g.face(side), float(poly.area), poly)

    def _box_poly(self, gid: int, side: str, b: tuple[float, float, float, float]) -> Polygon:
        return self._face_poly(gid, side, box(*b))

    def _face_poly(self, gid: int, side: str, st_poly: Polygon) -> Polygon:
        """An (s, t) polygon on a contacted face, in that face's frame, counter-clockwise."""
        g = self.grasps[gid]
        face = self.obj.faces[g.face(side)]
        sc, tc = float(face.centroid @ g.distal), float(face.centroid @ g.normal_h)
        uU, nU = float(g.distal @ face.u_axis), float(g.normal_h @ face.u_axis)
        uV, nV = float(g.distal @ face.v_axis), float(g.normal_h @ face.v_axis)
        p = affine_transform(st_poly, [uU, nU, uV, nV, -sc * uU - tc * nU, -sc * uV - tc * nV])
        if not p.exterior.is_ccw:
            p = Polygon(list(p.exterior.coords)[::-1])
        return p

    def angles(
        self, gid: int, d_left: float, d_right: float, fixed: str | None = None,
        chain: str = "reference",
    ) -> tuple[float, float] | None:
        """Finger angles holding grasp `gid` at these offsets (kinematics.py), cached here so
        the hand is not hashed on every call; `fixed` None: either closed chain (the left
        first); `chain`: the model's closed-chain rule, `reference` (through the proximal
        corner) or `touching` (through the end of the overlap that touches)."""
        k = (gid, d_left, d_right, fixed, chain)
        a = self._angles[k]
        if a is MISSING:
            a = self._angles.put(k, self.chain_angles(self.hand, gid, d_left, d_right, fixed,
                                                      chain))
        return a  # type: ignore[return-value]

    def chain_angles(self, hand: Hand, gid: int, d_left: float, d_right: float,
                     fixed: str | None, chain: str) -> tuple[float, float] | None:
        """`angles` for any hand (e.g. one without joint limits), uncached."""
        g = self.grasps[gid]
        lengths = (sliding_lengths(self.obj, g.left_face, g.right_face, g.distal)
                   if chain == "touching" else {})
        return closed_chain_angles(hand, d_left, d_right, g.width, fixed, chain, lengths,
                                   self.proximal_edge(gid, RIGHT) - self.proximal_edge(gid, LEFT))

    def contacts(self, s: GraspState) -> tuple[Contact, Contact]:
        return (
            self.contact(s.grasp, LEFT, s.d_left, s.z),
            self.contact(s.grasp, RIGHT, s.d_right, s.z),
        )

    # -- rotations about the hand normal --------------------------------------------------
    def _rotation(self, gid: int, ccw: bool) -> Rotation | None:
        """The new grasp, the angle and the new face's length along distal of a rotation.

        ccw turns the object right-handedly about the hand normal; in the object frame the
        hand turns the other way, so the left pad reaches the neighbour on the distal side of
        its face (cw: the proximal side). The angle is the cross-section's exterior angle, less
        than half a turn: the opposite face is no neighbour. (On a grasp turned in its face's
        plane, e.g. measured after the object turned on a pad, no neighbour lies along the
        hand normal, and the opposite face was taken for one: a half-turn 'rotation' swapping
        the two faces, which no plan file may hold.)
        """
        g = self.grasps[gid]
        nl = self.obj.faces[g.left_face].normal
        sign = -1.0 if ccw else 1.0
        best: tuple[float, str] | None = None
        for fid, f in self.obj.faces.items():
            if fid == g.left_face or abs(float(f.normal @ g.normal_h)) > SIN_TOL:
                continue
            # signed angle from nl to f.normal about normal_h
            ang = math.atan2(float(np.cross(nl, f.normal) @ g.normal_h), float(nl @ f.normal))
            a = sign * ang
            if 1e-6 < a < math.pi - 1e-6 and (best is None or a < best[0]):
                best = (a, fid)
        if best is None:
            return None
        alpha, _ = best
        R = rotation_about(g.normal_h, sign * alpha)
        new_distal = R @ g.distal
        new_left = self.face_near(R @ nl)
        if new_left is None or self.opposite(new_left) is None:
            return None
        ngid = self.grasp_id(new_left, new_distal)
        lo, hi = self.obj.faces[new_left].extent(self.grasps[ngid].distal)
        return Rotation(ngid, alpha, hi - lo)

    def roll_pivots(self, gid: int, ccw: bool) -> tuple[np.ndarray, np.ndarray]:
        """The two corners (object frame) a rotation rolls about (twin/rolling.py): the end of
        the position pad's face toward the new face and the opposite end of the torque pad's
        face. cw: the left face's proximal corner and the right face's distal corner; ccw: the
        right face's proximal corner and the left face's distal corner. Returns (left, right)."""
        k = (gid, ccw)
        got = self._roll_pivots.get(k)
        if got is not None:
            return got
        g = self.grasps[gid]

        def corner(side: str, distal_end: bool) -> np.ndarray:
            v = self.obj.faces[g.face(side)].vertices
            s = v @ g.distal
            pick = s >= s.max() - 1e-9 if distal_end else s <= s.min() + 1e-9
            c = v[pick].mean(axis=0)
            c.flags.writeable = False  # shared by every caller
            return c

        got = self._roll_pivots[k] = (corner(LEFT, ccw), corner(RIGHT, not ccw))
        return got

    def roll_shift(self, gid: int, ccw: bool) -> tuple[float, float] | None:
        """(d_left, d_right) shift of a rotation by rolling without slip (docs/model.md).

        Both pads high: the object rolls about one corner on each pad (roll_pivots) and the
        corners do not move on the pads, so each pad's corner keeps its distance from the
        joint. Before, a corner lies `c = V.u - s0` beyond the proximal edge of its face
        (u: distal, s0: the face's proximal edge along u); after, `c' = V.u' - s0'` beyond the
        new face's. So d' = d + c - c', the same for every d. For a convex cross-section this
        is cw: d_left - l(new left), d_right + l(old right); ccw: d_left + l(old left),
        d_right - l(new right); the reference `d +- l` uses the new left face's length for
        both, which agrees only when the old and new faces have equal length."""
        k = (gid, ccw)
        if k in self._roll_shift:
            return self._roll_shift[k]
        r = self.rotation(gid, ccw)
        out = None
        if r is not None:
            g, ng = self.grasps[gid], self.grasps[r.grasp]
            pivots = dict(zip(SIDES, self.roll_pivots(gid, ccw), strict=True))
            # the pivot ends the old face toward the new one: distal on the left pad for
            # ccw and on the right pad for cw, proximal otherwise
            distal_old = {LEFT: ccw, RIGHT: not ccw}
            sh = []
            for side in SIDES:
                v = pivots[side]
                lo, hi = self.obj.faces[g.face(side)].extent(g.distal)
                c_old = hi - lo if distal_old[side] else 0.0
                nf = self.obj.faces[ng.face(side)]
                nlo, nhi = nf.extent(ng.distal)
                if abs(float((v - nf.centroid) @ nf.normal)) <= ROLL_CORNER_TOL:
                    # the corner is an end of the new face too (any centrally symmetric
                    # section): its near end on the old face's side
                    c_new = 0.0 if distal_old[side] else nhi - nlo
                else:  # it is not on the new face: where it projects along the new distal
                    c_new = float(v @ ng.distal) - nlo
                sh.append(c_old - c_new)
            out = (sh[0], sh[1])
        self._roll_shift[k] = out
        return out

    def rotation_d_shift(self, gid: int, ccw: bool, rolling: bool) -> tuple[float, float] | None:
        """(d_left, d_right) shift of a rotation under a model's landing rule: `rolling`
        (roll_shift) or the reference's d_left +- l, d_right -+ l (MODEL.md §3)."""
        if rolling:
            return self.roll_shift(gid, ccw)
        r = self.rotation(gid, ccw)
        if r is None:
            return None
        sign = 1.0 if ccw else -1.0
        return sign * r.length, -sign * r.length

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

    def _pivot_frame(self, gid: int) -> PivotFrame | None:
        """Per-grasp constants of a pivot: angle, the new grasp and the proximal edges."""
        if gid in self._pivot_consts:
            return self._pivot_consts[gid]
        alpha = self.pivot_angle(gid)
        out = None
        if alpha is not None:
            g = self.grasps[gid]
            R = rotation_about(self.obj.faces[g.left_face].normal, alpha)
            ngid = self.grasp_id(g.left_face, R @ g.distal)
            ng = self.grasps[ngid]
            s0 = {sd: self.proximal_edge(gid, sd) for sd in SIDES}
            ns0 = {sd: self.proximal_edge(ngid, sd) for sd in SIDES}
            out = PivotFrame(alpha, math.cos(alpha), math.sin(alpha), ngid, s0, ns0, ng.t_centre)
        self._pivot_consts[gid] = out
        return out

    def _pivoted(self, s: GraspState) -> tuple[GraspState, float] | None:
        """The state after pivoting: the object turns about the contact normal through the
        left contact region's centre so that its proximal side goes down onto the table
        (its top tips toward the palm); the pads' rectangles turn with it and `d`, `z` are
        re-derived from the turned rectangles.

        In the hand's (distal s, normal t) coordinates of the face plane the turn by alpha
        about the left face's outward normal maps u to cos(a) u - sin(a) n and n to
        cos(a) n + sin(a) u, so everything reduces to a 2-D rotation about the centre c.
        """
        k = self._pivot_frame(s.grasp)
        if k is None:
            return None
        ca, sa, s0, ns0 = k.cos, k.sin, k.proximal, k.new_proximal
        g = self.grasps[s.grasp]
        cl = self.contact(s.grasp, LEFT, s.d_left, s.z)
        if cl.area <= 0:
            return None
        if cl.st_box is not None:
            b = cl.st_box
            sc, tc = 0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])
        else:
            fl = self.obj.faces[g.left_face]
            c3 = fl.to_3d(np.array([cl.polygon.centroid.coords[0]]))[0]
            sc, tc = float(c3 @ g.distal), float(c3 @ g.normal_h)
        c_new_s = ca * sc - sa * tc  # c . u'
        c_new_t = sa * sc + ca * tc  # c . n'
        d_new = {side: ns0[side] - c_new_s - (s0[side] - s.d(side) - sc) for side in SIDES}
        t_pad = g.t_centre + s.z
        z_new = c_new_t + (t_pad - tc) - k.new_t_centre
        return GraspState(k.grasp, rnd(d_new[LEFT]), rnd(d_new[RIGHT]), rnd(z_new)), k.angle


def face_direction(normal: np.ndarray, vertices: np.ndarray, u: np.ndarray,
                   max_angle: float = FACE_ANGLE_TOL) -> np.ndarray:
    """`u`, or the face's own direction nearest it within `max_angle`: an edge's
    direction or the perpendicular to an edge in the face, either sense."""
    best, out = math.cos(max_angle), u
    for i in range(len(vertices)):
        e = vertices[(i + 1) % len(vertices)] - vertices[i]
        e = e - float(e @ normal) * normal
        n_e = float(np.linalg.norm(e))
        if n_e < 1e-12:
            continue
        e = e / n_e
        p = np.cross(normal, e)
        for c in (e, -e, p, -p):
            dot = float(c @ u)
            if dot > best:
                best, out = dot, c
    return out if out is u else unit(out) + 0.0  # + 0.0: no -0.0 in the files
