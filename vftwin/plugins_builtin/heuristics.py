"""Built-in heuristics: `unfold` (admissible), `paper` (what the authors' code ran), `zero`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import product

import numpy as np
from shapely import Point, Polygon

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import SIDES, GraspState
from vftwin.model.unfolding import net
from vftwin.plugin_types import HeuristicFn
from vftwin.planner.problem import Problem

INF = math.inf


@dataclass(frozen=True)
class Zero:
    name: str = "zero"
    description: str = "h = 0 (A* becomes uniform-cost search)"
    admissible: bool = True

    def make(self, problem: Problem) -> HeuristicFn:
        return lambda s, a, pa: 0.0


def _goal_nets(problem: Problem, base: str) -> list[Polygon]:
    """Goal regions unfolded into the plane of face `base`."""
    nt = net(problem.obj, base)
    out = []
    for g in problem.goals:
        if g.face in nt.maps:
            out.append(Polygon(nt.to_net(g.face, problem.obj.region_3d(g))))
    return out


@dataclass(frozen=True)
class Paper:
    name: str = "paper"
    description: str = (
        "the authors' code: squared corner distances (cm^2) on the unfolded net, min over goal "
        "regions, mean of the fingers, x0.7 when an action repeats its parent's; use with "
        "weighted-astar --weight 100. Not admissible."
    )
    admissible: bool = False

    def make(self, problem: Problem) -> HeuristicFn:
        sp = problem.space
        goal_cache: dict[str, list[Polygon]] = {}

        def finger(s: GraspState, side: str) -> float:
            c = sp.contact(s.grasp, side, s.d(side), s.z)
            if c.area <= 0:
                return 0.0
            if c.face not in goal_cache:
                goal_cache[c.face] = _goal_nets(problem, c.face)
            corners = [Point(x, y) for x, y in c.polygon.exterior.coords[:-1]]
            best = INF
            for gpoly in goal_cache[c.face]:
                best = min(best, sum((gpoly.distance(p) * 100.0) ** 2 for p in corners))
            return 0.0 if best == INF else best

        def h(s: GraspState, a: str | None, pa: str | None) -> float:
            v = 0.5 * (finger(s, "left") + finger(s, "right"))
            return 0.7 * v if a is not None and a == pa else v

        return h


@dataclass(frozen=True)
class Unfold:
    name: str = "unfold"
    description: str = (
        "admissible: unfolds the belt of faces around the hand normal into a strip; the "
        "pads' height on the strip changes only by moves (10 per step) and the contacted "
        "faces only by rotations (3 per face), so h = min(pivot cost, 3 k + 10 m) with k the "
        "fewest rotations to faces holding goals for both fingers and m the fewest moves to a "
        "height whose pad band fits those goals"
    )
    admissible: bool = True

    def make(self, problem: Problem) -> HeuristicFn:
        return _UnfoldBound(problem)


class _UnfoldBound:
    """Lower bound on the cost-to-go from the belt of grasps that rotations reach."""

    def __init__(self, problem: Problem) -> None:
        self.p = problem
        self.rot = problem.costs["rotate"]
        self.move = problem.costs["move"]
        self.pivot = problem.costs["pivot"]
        self.cache: dict[int, tuple[bool, list[tuple[float, float]]]] = {}
        self.pos: dict[int, tuple[int, int]] = {}  # grasp -> (belt id, position)
        self.belts: list[list[int]] = []
        self.slide_cache: dict[tuple, float] = {}
        self.terminal_pivot = any(c.name == "nothing_after_pivot" for c in problem.constraints)

    # the belt: grasps reached by repeated ccw rotations, in order
    def _belt(self, gid: int) -> tuple[int, int]:
        if gid in self.pos:
            return self.pos[gid]
        sp = self.p.space
        seq = [gid]
        while True:
            r = sp.rotation(seq[-1], True)
            if r is None or r[0] == gid or r[0] in seq or len(seq) > 64:
                break
            seq.append(r[0])
        closed = r is not None and r[0] == gid
        bid = len(self.belts)
        self.belts.append(seq if closed else [gid])
        for i, g in enumerate(self.belts[bid]):
            self.pos[g] = (bid, i)
        return self.pos[gid]

    def _z_intervals(self, gid: int) -> tuple[bool, list[tuple[float, float]]]:
        """Pad-centre heights (object frame, along n_h) at which both fingers can be in a goal
        region at grasp `gid`: one interval per pair of goals; and whether both contacted faces
        hold a goal at all (a pivot keeps the faces)."""
        sp, p = self.p.space, self.p
        g = sp.grasps[gid]
        h = p.hand.pad_height
        per_side = []
        for side in SIDES:
            face = p.obj.faces[g.face(side)]
            ivs = []
            for goal in p.goals_on(face.id):
                a, b = face.extent(g.normal_h)
                pts = p.obj.region_3d(goal) @ g.normal_h
                ga, gb = float(pts.min()), float(pts.max())
                if _t_rectangular(face, g):
                    lo = ga + h / 2 if ga > a + 1e-9 else -INF
                    hi = gb - h / 2 if gb < b - 1e-9 else INF
                else:
                    lo, hi = -INF, INF  # the band's reach varies along the face: no bound
                if lo <= hi + 1e-12:
                    ivs.append((lo, hi))
            per_side.append(ivs)
        faces_ok = all(self.p.goals_on(g.face(side)) for side in SIDES)
        out = []
        for (l1, h1), (l2, h2) in product(*per_side):
            lo, hi = max(l1, l2), min(h1, h2)
            if lo <= hi + 1e-12:
                out.append((lo, hi))
        return faces_ok, out

    def __call__(self, s: GraspState, a: str | None, pa: str | None) -> float:
        if self.p.is_goal(s):
            return 0.0
        bid, i = self._belt(s.grasp)
        belt = self.belts[bid]
        m = len(belt)
        g = self.p.space.grasps[s.grasp]
        t = g.t_centre + s.z
        res = self.p.resolution
        # a pivot leaves the contacted faces as they are; with nothing allowed after it, the
        # faces must already hold goals and the pads must first rise to the pivot clearance
        piv_moves = self._moves(max(0.0, g.t_min + self.p.hand.pivot_clearance - t), res)
        pivot_branch = self.pivot + self.move * piv_moves if self.terminal_pivot else self.pivot
        best = INF if self.terminal_pivot else self.pivot
        for j, gj in enumerate(belt):
            k = min((j - i) % m, (i - j) % m)
            if self.rot * k >= best:
                continue
            if gj not in self.cache:
                self.cache[gj] = self._z_intervals(gj)
            faces_ok, ivs = self.cache[gj]
            if not faces_ok:
                continue
            # staying on these faces without rotating, the pads must also slide into the
            # goals' distal extent; a path that rotates away and back pays two rotations
            slides = min(self._slides(s), 2 * self.rot) if j == i else 0.0
            here = pivot_branch
            for lo, hi in ivs:
                moves = self._moves(max(0.0, lo - t, t - hi), res)
                here = min(here, self.move * moves + slides)
            best = min(best, self.rot * k + here)
        return best

    def _slides(self, s: GraspState) -> float:
        """Fewest slide steps putting each pad's distal extent inside a goal's (rectangular
        faces only; 0 where the face is not rectangular in the hand's axes)."""
        key = (s.grasp, s.d_left, s.d_right)
        if key in self.slide_cache:
            return self.slide_cache[key]
        p, g = self.p, self.p.space.grasps[s.grasp]
        L, res = p.hand.finger_length, p.resolution
        total = 0.0
        for side in SIDES:
            face = p.obj.faces[g.face(side)]
            if not _t_rectangular(face, g):
                continue
            a, b = face.extent(g.distal)
            d = s.d(side)
            steps = INF
            for goal in p.goals_on(face.id):
                pts = p.obj.region_3d(goal) @ g.distal
                ga, gb = float(pts.min()), float(pts.max())
                # contact spans [max(a - d, a), min(a - d + L, b)]: need it within [ga, gb]
                lo = a + L - gb if gb < b - 1e-9 else -INF  # d >= lo keeps the tip end in
                hi = a - ga if ga > a + 1e-9 else INF  # d <= hi keeps the proximal end in
                if lo > hi + 1e-12:
                    continue
                steps = min(steps, self._moves(max(0.0, lo - d, d - hi), res))
            total += 0.0 if steps == INF else steps * p.costs["slide"]
        self.slide_cache[key] = total
        return total

    @staticmethod
    def _moves(dist: float, res: float) -> int:
        return math.ceil(dist / res - 1e-6) if dist > 0 else 0


def _t_rectangular(face, g) -> bool:
    """True if every edge of `face` runs along the distal direction or the hand normal, so a
    pad band's extent along n_h on it does not depend on where along the face it lies."""
    for a, b in face.edges():
        e = b - a
        e = e / np.linalg.norm(e)
        if abs(float(e @ g.distal)) < 1 - 1e-6 and abs(float(e @ g.normal_h)) < 1 - 1e-6:
            return False
    return True


@hookimpl
def vftwin_register_heuristics(register) -> None:
    register(Unfold())
    register(Paper())
    register(Zero())
