"""The physics model's constraints (docs/model.md, "Named models"): a rotation must roll
inside the pads' friction cones, within the joint limits along the whole roll and on more
than half of each pad, a pivot needs the pads engaged far enough from the fingertips, pivots
and slides need the fingers near parallel, a move must not tip the object over with the low
pads' wedge, and a slide that takes the object over from the other pad needs the two closed
chains close together (the one constraint that remembers the last action's chain), a
slide's high pad alone must hold gravity's turn, and a slide's squeeze must land on the
high pad's contact.
Thresholds: the hand file's "physics" block; the reference model
(vftwin/data/models/reference.json) switches them off."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import LEFT, RIGHT, SIDES, GraspSpace, GraspState
from vftwin.model.rolling import roll_angles, roll_slope
from vftwin.model.tables import DL, DL_Z, MISSING, Cells, Table
from vftwin.planner.problem import Problem
from vftwin.plugins_builtin.constraint_base import ConstraintBase, Step, per_problem

EPS = 1e-9


def rotation_sense(problem: Problem, action: str) -> bool | None:
    """ccw (True/False) when `action` is a rotation of the built-in kind, else None."""
    return per_problem(problem, "_physics_rotations", _rotations).get(action)


def _rotations(problem: Problem) -> dict[str, bool]:
    return {p.name: bool(p.ccw) for p in problem.primitives
            if p.family == "rotate" and hasattr(p, "ccw")}


def finger_skew(problem: Problem, s: GraspState) -> float | None:
    """How far (rad) the fingers are from parallel in `s`, or None when no finger angles hold
    it (the primitive's own rule refuses such a state)."""
    a = problem.angles(s)
    return None if a is None else abs(a[0] - a[1])


def _cache(space: GraspSpace, name: str, cells: Cells = ()) -> Table:
    """A per-grasp-space table (it is per object and hand, like the results it holds; the
    disk cache stores it with the space, per grasp: vftwin/model/tables.py)."""
    tab = space.__dict__.get(name)
    if tab is None:
        tab = space.__dict__[name] = Table(cells=cells)
    return tab


def _memo(problem: Problem, name: str, cells: Cells, key: tuple[Any, ...],
          compute: Callable[..., Any], *args: Any) -> Any:
    """`compute(problem, *args)`, kept in the space's table `name` under `key` (`_cache`)."""
    tab = _cache(problem.space, name, cells)
    got = tab[key]
    if got is MISSING:
        got = tab.put(key, compute(problem, *args))
    return got


class RollFriction(ConstraintBase, name="roll_friction", families=("rotate",)):
    """a rotation rolls about one corner on each pad only if the line between them lies in
    both friction cones: mu_high x object friction >= roll_friction_margin x its slope
    (hand file physics block)"""

    def cuts_rotation(self, problem: Problem, gid: int, ccw: bool) -> bool:
        """Whether this constraint cuts every rotation `ccw` from grasp `gid` (it does not
        depend on d or z: the unfold heuristic's walks skip such rotations)."""
        return self._need(problem, gid, ccw) > problem.hand.mu_high * problem.obj.friction + EPS

    @staticmethod
    def _need(problem: Problem, gid: int, ccw: bool) -> float:
        tab = _cache(problem.space, "_roll_slope")
        k = (gid, ccw)
        v = tab[k]
        if v is MISSING:
            v = tab.put(k, roll_slope(problem.space, gid, ccw))
        return problem.hand.roll_friction_margin * v

    def judge(self, step: Step) -> str | None:
        problem, parent = step.problem, step.parent
        ccw = rotation_sense(problem, step.action)
        if ccw is None:
            return None
        sp, hand = problem.space, problem.hand
        need = self._need(problem, parent.grasp, ccw)
        mu = hand.mu_high * problem.obj.friction
        if mu + EPS >= need:
            return None
        g = sp.grasps[parent.grasp]
        length = need / hand.roll_friction_margin * g.width
        return (f"rolling this {length * 1e3:.0f} x {g.width * 1e3:.0f} mm cross-section needs "
                f"mu >= {need:.2f}, the pads have {mu:.2f}")


class RollJointLimits(ConstraintBase, name="roll_joint_limits", families=("rotate",)):
    """a rotation keeps both fingers roll_path_margin inside the joint limits along the
    whole roll (the four-bar of the two corners it rolls about) and ends at least
    roll_end_margin inside them (rad, hand file physics block)"""

    def judge(self, step: Step) -> str | None:
        problem, parent = step.problem, step.parent
        ccw = rotation_sense(problem, step.action)
        if ccw is None:
            return None
        # the models share a grasp space (and its disk file), and the start's finger angles
        # follow the model's closed-chain rule: the key carries it
        tab = _cache(problem.space, "_roll_limits", DL)
        k = (parent.grasp, parent.d_left, parent.d_right, ccw, problem.rules.closed_chain)
        v = tab[k]
        if v is MISSING:
            v = tab.put(k, self._why(problem, parent, ccw))
        return v

    @staticmethod
    def _why(problem: Problem, s: GraspState, ccw: bool) -> str | None:
        hand = problem.hand
        theta = problem.angles(s)
        if theta is None:
            return "no finger angles hold the object before the roll"
        path = roll_angles(problem.space, s, ccw, theta)
        if path is None:
            return "the corners cannot stay on both pads along the roll (the linkage locks)"
        lmax, rmin = float(path.theta_left.max()), float(path.theta_right.min())
        pm = hand.roll_path_margin
        lmax_ok, rmin_ok = hand.theta_left_max - pm, hand.theta_right_min + pm
        if lmax > lmax_ok + EPS or rmin < rmin_ok - EPS:
            which = (f"left finger reaches {lmax:.3f} rad (limit {hand.theta_left_max}, margin "
                     f"{pm:g})" if lmax > lmax_ok + EPS else
                     f"right finger reaches {rmin:.3f} rad (limit {hand.theta_right_min}, "
                     f"margin {pm:g})")
            return f"along the roll the {which}"
        m = hand.roll_end_margin
        el, er = float(path.theta_left[-1]), float(path.theta_right[-1])
        if el > hand.theta_left_max - m + EPS or er < hand.theta_right_min + m - EPS:
            return (f"the roll ends within {m:.2f} rad of a joint limit (left {el:.2f}, "
                    f"right {er:.2f} rad)")
        return None


def pad_band(problem: Problem, s: GraspState) -> float:
    """How much of the pads' height (m, along the hand normal) lies on the object at `s`:
    the pad's extent about its centre clipped to the object's."""
    g, h = problem.space.grasps[s.grasp], problem.hand.pad_height
    t = g.t_centre + s.z
    return max(0.0, min(g.t_max, t + h / 2) - max(g.t_min, t - h / 2))


class RollEngagement(ConstraintBase, name="roll_engagement", families=("rotate",)):
    """a rotation needs more than roll_min_engagement of each pad's height on the object
    (hand file physics block): rolling on the corner lines of a pad half off the object's
    end, the object twists out of the hand plane and lands off target (atlas)"""

    def judge(self, step: Step) -> str | None:
        hand = step.problem.hand
        band = pad_band(step.problem, step.parent)
        need = hand.roll_min_engagement * hand.pad_height
        if band <= need + EPS:
            return (f"{band * 1e3:.1f} mm of the pads' {hand.pad_height * 1e3:.0f} mm height "
                    f"lie on the object, a rotation needs more than {need * 1e3:.1f} mm")
        return None


class PivotEngagement(ConstraintBase, name="pivot_engagement", families=("pivot",)):
    """a pivot needs each pad's contact to reach at least pivot_engagement (m, hand file
    physics block) in from the fingertip: objects held on the pads' last millimetres
    slide out in the pivot's low stage"""

    def judge(self, step: Step) -> str | None:
        hand = step.problem.hand
        for side in SIDES:
            reach = hand.finger_length - step.parent.d(side)
            if reach < hand.pivot_engagement - EPS:
                return (f"the {side} contact reaches {reach * 1e3:.0f} mm in from the fingertip,"
                        f" a pivot needs {hand.pivot_engagement * 1e3:.0f} mm")
        return None


def pivot_tip_ratio(problem: Problem, s: GraspState) -> float:
    """The low pads' drag over gravity's hold against toppling in a pivot from `s`: in its
    second stage both pads are low and slide along the arc while the object stands on its
    table face, so their friction, move_grip_fraction x m g at the move grip (the mass
    cancels), pushes it at the contact's height h above the table in the arc's direction,
    which turns; gravity holds it with m g b, b the shortest distance from the centre of
    mass (on the table) to the footprint's edge (the real base polygon, the vertices at the
    table). 0 without a footprint (an edge on the table: the pivot's own rule decides), inf
    with the centre of mass outside it. Cached per grasp space and (grasp, z)."""
    return _memo(problem, "_pivot_tip_ratio", (), (s.grasp, s.z), _pivot_tip_ratio, s)


FOOTPRINT_TOL = 1e-3  # m: vertices this near the table plane are the footprint (scanned meshes)


def _pivot_tip_ratio(problem: Problem, s: GraspState) -> float:
    from shapely.geometry import MultiPoint, Point

    hand, g, obj = problem.hand, problem.space.grasps[s.grasp], problem.obj
    V = obj.vertices
    base = V[np.abs(V @ g.normal_h - g.t_min) < FOOTPRINT_TOL]
    across = np.cross(g.normal_h, g.distal)
    foot = MultiPoint([(float(v @ g.distal), float(v @ across)) for v in base]).convex_hull
    com = np.asarray(obj.spec.get("center_of_mass") or obj.centroid, dtype=float)
    c = Point(float(com @ g.distal), float(com @ across))
    if foot.geom_type != "Polygon":
        return 0.0  # no footprint (an edge or a corner on the table): not judged here
    if not foot.contains(c):
        return math.inf
    b = float(foot.exterior.distance(c))
    t = g.t_centre + s.z
    lo, hi = max(g.t_min, t - hand.pad_height / 2), min(g.t_max, t + hand.pad_height / 2)
    h = max(0.0, (lo + hi) / 2 - g.t_min)
    return math.inf if b <= EPS else hand.move_grip_fraction * h / b


class PivotTipping(ConstraintBase, name="pivot_tipping", families=("pivot",)):
    """a pivot's second stage drags the object standing on the table with both low pads
    along the arc: that drag at the contact's height must stay within pivot_tip_margin x
    gravity's moment about the footprint's nearest edge (statics with the move grip; hand
    file physics block; atlas: tall objects on a small base topple or slide out)"""

    def judge(self, step: Step) -> str | None:
        lim = step.problem.hand.pivot_tip_margin
        r = pivot_tip_ratio(step.problem, step.parent)
        if r > lim + EPS:
            return (f"in the pivot's low stage the pads' drag at the contact's height is "
                    f"{r:.2f} x gravity's moment about the object's nearest base edge, at "
                    f"most {lim:g}: a tall object on a small base topples")
        return None


class FingerSkew(ConstraintBase):
    """The fingers within the hand's `limit` (rad) of parallel at the step's start, or at
    both its ends (`both_ends`); `families` holds the one family it judges."""

    limit: str = ""
    both_ends: bool = False

    def judge(self, step: Step) -> str | None:
        (family,) = self.families or ("step",)  # the one family it judges
        lim = getattr(step.problem.hand, self.limit)
        ends = step.ends() if self.both_ends else ((None, step.parent),)
        for when, s in ends:
            skew = finger_skew(step.problem, s)
            if skew is not None and skew > lim + EPS:
                where = f"{when} the {family} the fingers" if when else "the fingers"
                return (f"{where} are {math.degrees(skew):.1f} deg from parallel, a {family} "
                        f"needs at most {math.degrees(lim):.1f} deg")
        return None


class PivotFingerSkew(FingerSkew, name="pivot_finger_skew", families=("pivot",)):
    """a pivot needs the fingers within pivot_max_skew (rad, hand file physics block) of
    parallel: two low pads at a larger angle wedge the object out in the low stage"""

    limit = "pivot_max_skew"


class SlideFingerSkew(FingerSkew, name="slide_finger_skew", families=("slide",)):
    """a slide needs the fingers within slide_max_skew (rad, hand file physics block) of
    parallel, before and after it: far from parallel the object slides out or the slide
    lands off target (atlas)"""

    limit, both_ends = "slide_max_skew", True


def base_lever(problem: Problem, gid: int, toward: int) -> float:
    """How far (m) the object's base edge lies from its centre of mass along the grasp's
    distal direction (`toward` +1) or against it (-1), the object standing on the table (its
    face at t_min along the hand normal): the lever of gravity against tipping that way. 0 when
    the object stands on an edge there."""
    tab = _cache(problem.space, "_base_lever")
    k = (gid, toward)
    v = tab[k]
    if v is MISSING:
        g, obj = problem.space.grasps[gid], problem.obj
        V = obj.vertices
        base = V[np.abs(V @ g.normal_h - g.t_min) < 1e-6]
        com = np.asarray(obj.spec.get("center_of_mass") or obj.centroid, dtype=float)
        u = toward * g.distal
        v = tab.put(k, max(0.0, float((base @ u).max() - com @ u)) if len(base) else 0.0)
    return v


def tip_ratio(problem: Problem, s: GraspState) -> tuple[float, int] | None:
    """The wedge's tipping moment over gravity's in a move from `s` (both pads low, the
    object standing on the table), and the way it tips (+1 toward the fingertips), or None
    when no finger angles hold `s`. Fingers `skew` from parallel squeezing with F push the
    object toward the opening with 2 F sin(skew/2) (the low pads' friction is spent along the
    move), at the contact's height h above the table; gravity holds it with m g b about the
    base edge (`base_lever`). F is the move grip, move_grip_fraction x m g / (2 mu_low mu_obj),
    so the mass cancels. Cached per grasp space and closed-chain rule (every move asks)."""
    k = (s.grasp, s.d_left, s.d_right, s.z, problem.rules.closed_chain)
    return _memo(problem, "_tip_ratio", DL_Z, k, _tip_ratio, s)


def _tip_ratio(problem: Problem, s: GraspState) -> tuple[float, int] | None:
    a = problem.angles(s)
    if a is None:
        return None
    skew = a[0] - a[1]  # > 0: the fingers open toward their tips
    if abs(skew) < EPS:
        return 0.0, 1
    hand, g = problem.hand, problem.space.grasps[s.grasp]
    toward = 1 if skew > 0 else -1
    t = g.t_centre + s.z
    lo, hi = max(g.t_min, t - hand.pad_height / 2), min(g.t_max, t + hand.pad_height / 2)
    h = max(0.0, (lo + hi) / 2 - g.t_min)
    grip = hand.move_grip_fraction / (2.0 * max(hand.mu_low * problem.obj.friction, 1e-6))
    b = base_lever(problem, s.grasp, toward)
    push = 2.0 * grip * math.sin(abs(skew) / 2.0) * h
    return (math.inf if b <= EPS else push / b), toward


class MoveTipping(ConstraintBase, name="move_tipping", families=("move",)):
    """a move squeezes the object standing on the table between two low pads: fingers off
    parallel push it toward their opening at the contact's height, and that moment must
    stay within move_tip_margin x gravity's about the base edge (move grip:
    move_grip_fraction x weight / (2 mu_low); hand file physics block)"""

    def judge(self, step: Step) -> str | None:
        lim = step.problem.hand.move_tip_margin
        for when, s in step.ends():
            got = tip_ratio(step.problem, s)
            if got is not None and got[0] > lim + EPS:
                way = "fingertips" if got[1] > 0 else "palm"
                skew = finger_skew(step.problem, s) or 0.0
                return (f"{when} the move the fingers are {math.degrees(skew):.1f} deg from "
                        f"parallel: the low pads' wedge tips the object toward the {way} "
                        f"({got[0]:.2f} x gravity's moment about its base edge, at most "
                        f"{lim:g})")
        return None


SPIN_RADIUS = 0.383  # mean distance from its centre of a square patch's points, / its side


def spin_ratio(problem: Problem, s: GraspState, side: str) -> float:
    """Gravity's moment about `side`'s pad normal over that pad's torsional friction, with
    the pad alone holding the object (a slide's high pad): the object's weight m g acts
    along the hand normal, in the pad's plane, at its centre of mass, which lies `lever`
    along the finger from the contact's centre; the pad resists turning with
    mu_high x object friction x slide_grip_force x r, r the contact's mean radius
    (SPIN_RADIUS x sqrt(area), exact for a square patch, 3 % more for a 1:2 rectangle).
    Infinite without a contact. Cached per grasp space and (grasp, d, z, side)."""
    k = (s.grasp, s.d_left, s.d_right, s.z, side)
    return _memo(problem, "_spin_ratio", DL_Z, k, _spin_ratio, s, side)


def _spin_ratio(problem: Problem, s: GraspState, side: str) -> float:
    sp, obj, hand = problem.space, problem.obj, problem.hand
    c = sp.contact(s.grasp, side, s.d(side), s.z)
    if c.area <= 0 or c.polygon.is_empty:
        return math.inf
    face = obj.faces[c.face]
    centre = face.to_3d(np.array([[c.polygon.centroid.x, c.polygon.centroid.y]]))[0]
    com = np.asarray(obj.spec.get("center_of_mass") or obj.centroid, dtype=float)
    lever = abs(float((com - centre) @ sp.grasps[s.grasp].distal))
    hold = (hand.mu_high * obj.friction * hand.slide_grip_force * SPIN_RADIUS
            * math.sqrt(c.area))
    return obj.mass * 9.81 * lever / max(hold, EPS)


class SlideSpin(ConstraintBase, name="slide_spin", families=("slide",)):
    """in a slide the high pad alone holds the object (the other is low): gravity turns it
    about that pad's normal with m g x the centre of mass's lever along the finger from
    the contact's centre, which must stay within slide_spin_margin x the pad's torsional
    friction at slide_grip_force (hand file physics block; atlas: beyond it the object
    turned 15-20 deg on the pad and landed 10 mm low)"""

    def judge(self, step: Step) -> str | None:
        problem = step.problem
        side = chain_of(problem, step.action)
        if side is None:
            return None
        lim = problem.hand.slide_spin_margin
        for when, s in step.ends():
            r = spin_ratio(problem, s, side)
            if r > lim + EPS:
                return (f"{when} the slide the {side} pad alone holds the object, whose "
                        f"centre of mass lies off the contact along the finger: gravity's "
                        f"turn about the pad's normal is {r:.2f} x its torsional friction, at "
                        f"most {lim:g}")
        return None


def wedge_clearance(problem: Problem, s: GraspState, keep: str) -> float | None:
    """How far (m, along the finger) inside the high pad's contact the squeeze's line lands in
    a slide that keeps the object flat on `keep`'s pad; negative: beyond it (the object then
    turns out over the contact's end). The fingers `delta` from parallel (keep's chain angles)
    squeeze through the low pad's nearest point of its face: its proximal corner when they open
    toward their tips, else its distal corner or the low fingertip. That push acts along the
    low pad's normal, so it crosses the width w to the high face w tan(delta) further toward the
    opening; the high pad's reaction lies within its contact, from the high face's proximal edge
    to its distal edge or the fingertip (the faces' real edges along distal, not a symmetric
    stand-in). None when the chain has no angles. Cached per grasp space, grasp, d and chain."""
    k = (s.grasp, s.d_left, s.d_right, keep, problem.rules.closed_chain)
    return _memo(problem, "_wedge_clearance", DL, k, _wedge_clearance, s, keep)


def _wedge_clearance(problem: Problem, s: GraspState, keep: str) -> float | None:
    a = problem.angles(s, keep)
    if a is None:
        return None
    sp, L = problem.space, problem.hand.finger_length
    g = sp.grasps[s.grasp]
    low = RIGHT if keep == LEFT else LEFT
    lo_h, hi_h = problem.obj.faces[g.face(keep)].extent(g.distal)
    lo_l, hi_l = problem.obj.faces[g.face(low)].extent(g.distal)
    delta = a[0] - a[1]  # > 0: the fingers open toward their tips
    shift = g.width * math.tan(abs(delta))
    if delta > 0:
        return min(hi_h, lo_h + L - s.d(keep)) - (lo_l + shift)
    return (min(hi_l, lo_l + L - s.d(low)) - shift) - lo_h


class SlideWedge(ConstraintBase, name="slide_wedge", families=("slide",)):
    """in a slide the high pad holds the object and the low pad only squeezes: that push,
    along the low pad's normal from its face's nearest corner, must land on the high pad's
    contact (statics, no threshold: the reaction cannot lie outside the contact); beyond it
    the object turns out over the contact's end (atlas: 0 of 64 such slides landed)"""

    def judge(self, step: Step) -> str | None:
        problem = step.problem
        keep = chain_of(problem, step.action)
        if keep is None:
            return None
        for when, s in step.ends():
            m = wedge_clearance(problem, s, keep)
            if m is not None and m < -EPS:
                way = "open" if fingers_open_tipward(problem, s, keep) else "close"
                return (f"{when} the slide the squeeze through the low pad's corner lands "
                        f"{-m * 1e3:.1f} mm beyond the {keep} pad's contact (the fingers "
                        f"{way} toward their tips): the object turns out of the grip")
        return None


BEARING_TOL = 5e-4  # m: contact corners this near the nearest one along distal are its edge


def bearing_length(problem: Problem, s: GraspState, keep: str) -> float | None:
    """The length (m, along the hand normal) of the line the low pad bears on in a slide that
    keeps the object flat on `keep`'s pad, the fingers at least slide_bearing_skew from
    parallel (keep's chain angles): the low contact's edge nearest that pad, its proximal end
    when the fingers open toward their tips, else its distal end (the face's own edge, or the
    pad's tip across the face). 0 for a vertex (a polygon end cap's corner). None when the
    fingers are nearer parallel (the soft pad lies flat on the face), the chain has no angles
    or the low pad no contact. Cached per grasp space and (grasp, d, z, chain)."""
    k = (s.grasp, s.d_left, s.d_right, s.z, keep, problem.rules.closed_chain)
    return _memo(problem, "_bearing_length", DL_Z, k, _bearing_length, s, keep)


def _bearing_length(problem: Problem, s: GraspState, keep: str) -> float | None:
    a = problem.angles(s, keep)
    if a is None or abs(a[0] - a[1]) < problem.hand.slide_bearing_skew - EPS:
        return None
    sp = problem.space
    low = RIGHT if keep == LEFT else LEFT
    c = sp.contact(s.grasp, low, s.d(low), s.z)
    if c.area <= 0 or c.polygon.is_empty:
        return None
    g = sp.grasps[s.grasp]
    pts = problem.obj.faces[c.face].to_3d(np.asarray(c.polygon.exterior.coords))
    along, up = pts @ g.distal, pts @ g.normal_h
    if a[0] > a[1]:  # open toward the tips: the proximal end bears
        edge = up[along <= along.min() + BEARING_TOL]
    else:
        edge = up[along >= along.max() - BEARING_TOL]
    return float(edge.max() - edge.min())


class SlideBearing(ConstraintBase, name="slide_bearing", families=("slide",)):
    """fingers slide_bearing_skew or more from parallel in a slide do not lie flat on the
    object: the low pad bears on its face's nearest edge, which must be at least
    slide_min_bearing long within the pad's height; on a vertex (a polygon end cap's corner)
    or a short edge the object turns or slides off target (hand file physics block; atlas:
    7 of 46 such model-feasible slides landed)"""

    def judge(self, step: Step) -> str | None:
        problem = step.problem
        keep = chain_of(problem, step.action)
        if keep is None:
            return None
        need = problem.hand.slide_min_bearing
        for when, s in step.ends():
            n = bearing_length(problem, s, keep)
            if n is not None and n < need - EPS:
                what = "a corner" if n < 1e-4 else f"an edge {n * 1e3:.1f} mm long"
                return (f"{when} the slide the fingers are far from parallel and the low pad "
                        f"bears on {what} of its face: a slide needs an edge of "
                        f"{need * 1e3:.1f} mm")
        return None


def chain_of(problem: Problem, action: str | None) -> str | None:
    """The pad `action` leaves the object flat on (its primitive's `fixed`: a slide's high
    pad, a rotation's position pad), or None for primitives without one and for the start."""
    return per_problem(problem, "_physics_chains", _chains).get(action)


def _chains(problem: Problem) -> dict[str, str]:
    return {p.name: p.fixed for p in problem.primitives if getattr(p, "fixed", None) in SIDES}


def held_chain(problem: Problem, s: GraspState, last: str | None) -> str | None:
    """The chain the object lies in at `s` after `last`: the pad `last` left it flat on, or,
    after the start and primitives without one (moves, pivots), the left chain when its
    angles exist, else the right one: the plan file's and the twin's start rule
    (vftwin.planner.planfile.snapshot, vftwin.twin.grasp_frames.snapshot_chain)."""
    got = chain_of(problem, last)
    if got is not None:
        return got
    if problem.angles(s, LEFT) is not None:
        return LEFT
    return RIGHT if problem.angles(s, RIGHT) is not None else None


def slide_sign(problem: Problem, action: str) -> int:
    """+1 when the slide `action` moves its finger's contact toward the fingertip (d grows),
    -1 toward the palm, 0 for a primitive that does not say (`sign`)."""
    return per_problem(problem, "_physics_slide_signs", _slide_signs).get(action, 0)


def _slide_signs(problem: Problem) -> dict[str, int]:
    return {p.name: int(getattr(p, "sign", 0) or 0) for p in problem.primitives}


def chain_gap(problem: Problem, s: GraspState) -> float | None:
    """How far apart (rad, the larger finger) the two closed chains put the fingers at `s`:
    the turn the object makes when the pad it lies flat on changes; None unless both exist.
    Cached per grasp space and (grasp, d_left, d_right): the search asks for every child."""
    tab = _cache(problem.space, "_chain_gap", DL)
    k = (s.grasp, s.d_left, s.d_right, problem.rules.closed_chain)
    got = tab[k]
    if got is MISSING:
        a, b = problem.angles(s, LEFT), problem.angles(s, RIGHT)
        got = tab.put(k, None if a is None or b is None
                      else max(abs(a[0] - b[0]), abs(a[1] - b[1])))
    return got


def fingers_open_tipward(problem: Problem, s: GraspState, chain: str) -> bool:
    """Do the fingers open toward their tips (theta_left > theta_right) in `chain`'s angles at
    `s`? The object then lies flat on that chain's pad and the other pad bears on its face's
    proximal corner only; False when the chain has no angles there."""
    a = problem.angles(s, chain)
    return a is not None and a[0] - a[1] > EPS


MOVED = "moved"  # a node's chain memory after a move (slide_chain_switch)


def _after_move(problem: Problem, action: str | None) -> bool:
    """Is `action` a move? A move holds the fingers where they are, so the object stays
    flat on the pad it lay on before it, which the node does not remember."""
    if action is None:
        return False
    return per_problem(problem, "_physics_moves", _moves).get(action, False)


def _moves(problem: Problem) -> dict[str, bool]:
    return {p.name: getattr(p, "family", None) == "move" for p in problem.primitives}


class SlideChainSwitch(ConstraintBase, name="slide_chain_switch", families=("slide",),
                       uses_last_action=True):
    """a slide keeps the object flat on its high pad; when the step before left it flat on
    the other pad, the slide starts by turning it over to the high one, and the two
    chains' finger angles must then lie within slide_switch_max, or
    slide_switch_max_tipward for a slide toward the fingertip, or slide_switch_max_opening
    for one toward the fingertip while the fingers open toward their tips (the high pad
    touches only the face's proximal corner, the squeeze has no couple to turn the object
    onto it, and the step's carry, which the turn makes, is lost) (rad, hand file physics
    block; atlas)"""

    def memory_for(self, problem: Problem) -> Callable[[str | None, GraspState], str | None]:
        """A node remembers the chain its last action left the object in, where it matters:
        at states whose two chains lie further apart than the smallest of the limits
        (elsewhere no slide is refused, so paths that arrive in either chain are one node);
        MOVED there after a move (the slide after it is judged as a switch from the other
        chain, not by the start's rule); None: the start's rule, as after a pivot."""
        hand = problem.hand
        lim = min(hand.slide_switch_max, hand.slide_switch_max_tipward)
        opening = min(lim, hand.slide_switch_max_opening)

        def memory(action: str | None, s: GraspState) -> str | None:
            chain = chain_of(problem, action)
            if chain is None and not _after_move(problem, action):
                return None
            gap = chain_gap(problem, s)
            # beyond the opening limit a switch is judged (its reach at least, its gap where
            # the fingers open): the node remembers its chain, or that a move reached it
            if gap is None or gap <= opening + EPS:
                return None
            return MOVED if chain is None else chain

        return memory

    def judge(self, step: Step) -> str | None:
        problem, parent, parent_action = step.problem, step.parent, step.last
        keep = chain_of(problem, step.action)
        if keep is None:
            return None
        before = (problem.start_chain if parent_action is None and problem.start_chain in SIDES
                  and parent == problem.start else held_chain(problem, parent, parent_action))
        if before == keep and _after_move(problem, parent_action):
            before = RIGHT if keep == LEFT else LEFT
        if before is None or before == keep:
            return None
        hand = problem.hand
        gap = chain_gap(problem, parent)
        reach = min(hand.finger_length - s.d(keep) for _, s in step.ends())
        turns = gap is not None and gap > min(hand.slide_switch_max, hand.slide_switch_max_tipward,
                                              hand.slide_switch_max_opening) + EPS
        if turns and reach < hand.slide_switch_min_reach - EPS:
            return (f"the object lies flat on the {before} pad and this slide keeps it on the "
                    f"{keep} one, whose contact reaches {reach * 1e3:.0f} mm in from the "
                    f"fingertip: a slide that switches needs "
                    f"{hand.slide_switch_min_reach * 1e3:.0f} mm")
        sign = slide_sign(problem, step.action)
        opening = sign >= 0 and fingers_open_tipward(problem, parent, before)
        lim = (hand.slide_switch_max_tipward if sign > 0 else hand.slide_switch_max if sign < 0
               else min(hand.slide_switch_max, hand.slide_switch_max_tipward))
        opening = opening and hand.slide_switch_max_opening < lim
        if opening:
            lim = hand.slide_switch_max_opening
        if gap is not None and gap > lim + EPS:
            way = ("toward the fingertip" if sign > 0 else "toward the palm" if sign < 0
                   else "of unknown direction")
            if opening:
                way += " with the fingers opening toward their tips"
            return (f"the object lies flat on the {before} pad and this slide keeps it on the "
                    f"{keep} one: the chains are {math.degrees(gap):.1f} deg apart, a slide "
                    f"{way} may switch at most {math.degrees(lim):.1f} deg")
        return None


@hookimpl
def vftwin_register_constraints(register) -> None:
    for constraint in (RollFriction, RollJointLimits, RollEngagement, PivotEngagement,
                       PivotTipping, PivotFingerSkew, SlideFingerSkew, MoveTipping,
                       SlideChainSwitch, SlideSpin, SlideWedge, SlideBearing):
        register(constraint())
