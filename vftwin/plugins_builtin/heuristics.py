"""Built-in heuristics: `unfold` (admissible), `paper` (what the authors' code ran), `zero`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import product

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
        self.pivot_cache: dict[tuple, float] = {}
        self.landing_cache: dict[int, list[tuple[float, float]] | None] = {}
        self._lat: tuple[float, float] | None | bool = False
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
                if sp.face_st_box(gid, side) is not None:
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
        move_lo = g.t_min + self.p.hand.move_clearance
        move_hi = g.t_max - self.p.hand.pad_height / 2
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
            if self.terminal_pivot:
                landings = self._landings(gj)
                if landings is not None:
                    k2 = (gj, round(t, 9), s.d_left if j == i else None)
                    if k2 not in self.pivot_cache:
                        self.pivot_cache[k2] = self._pivot_bound(landings, t, k2[2])
                    here = self.pivot_cache[k2]
            for lo, hi in ivs:
                if lo - 1e-9 <= t <= hi + 1e-9:
                    here = min(here, slides)
                    continue
                # moves keep the pads within [t_min + clearance, t_max - pad/2] (MODEL.md §3)
                lo, hi = max(lo, move_lo), min(hi, move_hi)
                if t < move_lo - 1e-9 or t > move_hi + 1e-9 or lo > hi + 1e-9:
                    continue
                moves = self._moves(max(0.0, lo - t, t - hi), res)
                here = min(here, self.move * moves + slides)
            best = min(best, self.rot * k + here)
        return best

    def _lattice(self) -> tuple[float, float] | None:
        """(t offset, d_left offset) of the lattice the pads' height and d_left live on, or
        None when rotations can leave it (a face length that is not a multiple of the
        resolution) - then the pivot bound below is not used."""
        if self._lat is not False:
            return self._lat  # type: ignore[return-value]
        p, res = self.p, self.p.resolution
        lat = None
        bid, _ = self._belt(p.start.grasp)
        ok = True
        for gid in self.belts[bid]:
            r = p.space.rotation(gid, True)
            if r is not None and abs(r[2] / res - round(r[2] / res)) > 1e-6:
                ok = False
            g = p.space.grasps[gid]
            g0 = p.space.grasps[p.start.grasp]
            if abs(g.t_centre - g0.t_centre) > 1e-9:
                ok = False
        if ok:
            g0 = p.space.grasps[p.start.grasp]
            lat = ((g0.t_centre + p.start.z) % res, p.start.d_left % res)
        self._lat = lat
        return lat

    def _landings(self, gid: int) -> list[tuple[float, float]] | None:
        """Pad heights t and d_left on the lattice from which a pivot at grasp `gid` puts the
        left contact inside a goal (the pivot's own limits included); None = no bound."""
        if gid in self.landing_cache:
            return self.landing_cache[gid]
        lat = self._lattice()
        out: list[tuple[float, float]] | None = None
        if lat is not None:
            p, sp, res = self.p, self.p.space, self.p.resolution
            hand, g = p.hand, sp.grasps[gid]
            from vftwin.model.grasp import rnd

            t_lo = g.t_min + hand.pivot_clearance
            t_hi = g.t_max
            ts = [lat[0] + k * res for k in range(int((t_hi - lat[0]) // res) + 2)]
            ts += [lat[0] - k * res for k in range(1, int((lat[0] - g.t_min) // res) + 2)]
            ds = [lat[1] + k * res for k in range(int(hand.d_max // res) + 2)]
            out = []
            for t in ts:
                if t < t_lo - 1e-9 or t > t_hi + 1e-9:
                    continue
                for d in ds:
                    if d < hand.d_min - 1e-9 or d > hand.d_max + 1e-9:
                        continue
                    st = GraspState(gid, rnd(d), rnd(d), rnd(t - g.t_centre))
                    r = sp.pivoted(st)
                    if r is None:
                        continue
                    new = r[0]
                    if p.overlap(new.grasp, "left", new.d_left, new.z) >= 1 - p.goal_tol:
                        out.append((t, d))
        self.landing_cache[gid] = out
        return out

    def _pivot_bound(self, landings: list[tuple[float, float]], t: float, d_left: float | None) -> float:
        """25 + the fewest moves (and, without rotating, slides of the left pad) to a
        height and d_left from which the pivot lands the left contact in a goal."""
        res, best = self.p.resolution, INF
        for tt, dd in landings:
            c = self.move * self._moves(abs(tt - t), res)
            if d_left is not None:
                c += min(self._moves(abs(dd - d_left), res) * self.p.costs["slide"], 2 * self.rot)
            best = min(best, c)
        return self.pivot + best

    def _slides(self, s: GraspState) -> float:
        """Fewest slide steps putting each pad's distal extent inside a goal's (rectangular
        faces only; 0 where the face is not rectangular in the hand's axes)."""
        key = (s.grasp, s.d_left, s.d_right)
        if key in self.slide_cache:
            return self.slide_cache[key]
        p, sp, g = self.p, self.p.space, self.p.space.grasps[s.grasp]
        L, res = p.hand.finger_length, p.resolution
        total = 0.0
        for side in SIDES:
            face = p.obj.faces[g.face(side)]
            if sp.face_st_box(s.grasp, side) is None:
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


@hookimpl
def vftwin_register_heuristics(register) -> None:
    register(Unfold())
    register(Paper())
    register(Zero())
