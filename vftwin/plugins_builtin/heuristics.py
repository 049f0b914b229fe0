"""Built-in heuristics: `unfold` (admissible), `paper` (what the authors' code ran), `zero`."""

from __future__ import annotations

import bisect
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import product

from shapely import Point, Polygon, box

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import SIDES, GraspState, rnd
from vftwin.model.tables import DL_Z, MISSING, Table
from vftwin.model.unfolding import net
from vftwin.planner import cache_codec
from vftwin.planner.problem import Problem
from vftwin.plugin_types import HeuristicFn

INF = math.inf
UNFOLD_FAMILIES = ("slide", "rotate", "move", "pivot")  # what unfold's bound is exact for
# the actuated palm's steps (vftwin/plugins_builtin/palm.py): they keep the faces, d and the
# pad height, so the bound, which ignores joint limits and hence the palm width, counts them
# as 0 and stays a lower bound (its one width-dependent test, _goal_pair_exists, is skipped
# for an actuated hand)
PALM_FAMILY = "palm"
MAX_WALK = 8  # rotations: walks along the belt enumerated exactly up to this many


@dataclass(frozen=True)
class Zero:
    name: str = "zero"
    description: str = "h = 0 (A* becomes uniform-cost search)"
    admissible: bool = True
    reusable: bool = True

    def make(self, problem: Problem) -> HeuristicFn:
        return lambda s, a, pa: 0.0

    def unmet_assumptions(self, primitives: Sequence[object], constraints: Sequence[str]
                          ) -> list[str]:
        """h = 0 is a lower bound as long as no primitive has a negative cost."""
        return [f"primitive {getattr(p, 'name', '?')!r} declares a negative cost"
                for p in primitives if float(getattr(p, "reference_cost", 0.0)) < 0]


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
    reusable: bool = True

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
        "admissible: unfolds the belt of faces around the hand normal into a strip; on it "
        "the contacted faces change only by rotations (3 each, shifting d by the new face's "
        "length), the pads' height only by moves (10 per step), d only by slides (1 per step) "
        "and a last pivot (25) must land both contacts in goals; h is the cheapest such "
        "combination over walks along the belt"
    )
    admissible: bool = True
    families: tuple[str, ...] = UNFOLD_FAMILIES
    reusable: bool = True  # depends only on what Problem.reuse_key holds

    def make(self, problem: Problem) -> HeuristicFn:
        return _UnfoldBound(problem)

    def unmet_assumptions(self, primitives: Sequence[object], constraints: Sequence[str]
                          ) -> list[str]:
        """The bound is exact per family for the built-in primitives only: a primitive of
        another family (or a plugin's primitive in one of these families, which may change
        the grasp differently) can reach the goal more cheaply than the bound says. Without
        `nothing_after_pivot` the bound stays admissible (it falls back to the pivot's cost
        for any plan with a pivot), so that is not an assumption."""
        out = []
        for p in primitives:
            fam = str(getattr(p, "family", ""))
            name = getattr(p, "name", "?")
            if fam == PALM_FAMILY and type(p).__module__ == "vftwin.plugins_builtin.palm":
                continue  # bounded by 0: a palm step changes no face, d or height (below)
            if fam not in self.families:
                out.append(f"primitive {name!r} has family {fam!r}: unfold's bound knows only "
                           f"{', '.join(self.families)}")
            elif not type(p).__module__.startswith("vftwin.plugins_builtin."):
                out.append(f"primitive {name!r} (family {fam!r}) is not a built-in one: unfold's "
                           f"bound assumes every {fam} changes the grasp as the built-in ones do")
        return out


@cache_codec.allow  # stored in the disk cache as its state (data, never code)
class _UnfoldBound:
    """Lower bound on the cost-to-go from the belt of grasps that rotations reach.

    Relaxation: joint limits, the d range and the order of actions are ignored; what remains
    is exact per action family. Rotations are the only way to change the contacted faces and
    shift d by known amounts, moves the only way to change the pads' height, slides the only
    other way to change d, and with `nothing_after_pivot` a pivot keeps the faces and must
    land both contacts in goals from a height and d on the resolution lattice.
    `tests/planner/test_admissible.py` checks the bound against exact costs-to-go."""

    def __init__(self, problem: Problem) -> None:
        self.p = problem
        self.rot = problem.step_costs["rotate"]
        self.move = problem.step_costs["move"]
        self.pivot = problem.step_costs["pivot"]
        self.cache: dict[int, tuple[bool, list[tuple[float, float]]]] = {}
        self.pos: dict[int, tuple[int, int]] = {}  # grasp -> (belt id, position)
        self.belts: list[list[int]] = []
        # per belt: the (d_left, d_right) shift of each ccw and each cw rotation, lattice
        # snap included (vftwin/model/lattice.py: the same for every state on the lattice)
        self.shifts: list[tuple[list[tuple[float, float]] | None, ...]] = []
        self.slide_cache: dict[tuple, float] = {}
        self.d_iv_cache: dict[tuple, list[tuple[float, float]] | None] = {}
        self.h_cache: dict[GraspState, float] = {}
        # estimates in the disk cache's form, read per grasp (vftwin/model/tables.py)
        self.h_disk = Table(cells=DL_Z)
        self.pivot_cache: dict[tuple, float] = {}
        self.move_windows: dict[int, tuple[float, float]] = {}
        self.pair_cache: dict[int, bool] = {}
        self.route_cache: dict[tuple, list[tuple[int, float]]] = {}
        self.order_cache: dict[tuple[int, int], list[int]] = {}  # belt positions, nearest first
        self.landing_cache: dict[int, dict[float, tuple[list[float], list[float]]]] = {}
        self.terminal_pivot = any(c.name == "nothing_after_pivot" for c in problem.constraints)
        # constraints that cut every rotation of a grasp one way, whatever d and z are
        # (`cuts_rotation(problem, grasp, ccw)`, e.g. roll_friction): walks never take them
        self.rotation_cuts = [c for c in problem.constraints if hasattr(c, "cuts_rotation")]
        self.allowed: list[list[tuple[bool, bool]]] = []  # per belt, per position: ccw, cw
        self.workspace = any(c.name == "workspace" for c in problem.constraints)

    # the belt: grasps reached by repeated ccw rotations, in order
    def _belt(self, gid: int) -> tuple[int, int]:
        if gid in self.pos:
            return self.pos[gid]
        sp = self.p.space
        seq = [gid]
        while True:
            r = sp.rotation(seq[-1], True)
            if r is None or r.grasp == gid or r.grasp in seq or len(seq) > 64:
                break
            seq.append(r.grasp)
        closed = r is not None and r.grasp == gid
        bid = len(self.belts)
        self.belts.append(seq if closed else [gid])
        belt = self.belts[bid]
        m = len(belt)
        lat = self.p.lattice
        lccw = [lat.rotation_shift(belt[q], True) for q in range(m)]
        lcw = [lat.rotation_shift(belt[q], False) for q in range(m)]
        ok_ccw = m > 1 and all(r and r[0] == belt[(q + 1) % m] for q, r in enumerate(lccw))
        ok_cw = m > 1 and all(r and r[0] == belt[(q - 1) % m] for q, r in enumerate(lcw))
        self.shifts.append(
            (
                [(r[1], r[2]) for r in lccw] if ok_ccw else None,  # type: ignore[index]
                [(r[1], r[2]) for r in lcw] if ok_cw else None,  # type: ignore[index]
            )
        )
        self.allowed.append([
            tuple(not any(c.cuts_rotation(self.p, g, ccw) for c in self.rotation_cuts)
                  for ccw in (True, False)) for g in belt])  # type: ignore[misc]
        for i, g in enumerate(self.belts[bid]):
            self.pos[g] = (bid, i)
        return self.pos[gid]

    def _move_window(self, bid: int) -> tuple[float, float]:
        """The widest pad-height window in which a move is possible on some grasp of a belt."""
        w = self.move_windows.get(bid)
        if w is None:
            sp, hand = self.p.space, self.p.hand
            gs = [sp.grasps[g] for g in self.belts[bid]]
            w = self.move_windows[bid] = (
                min(g.t_min for g in gs) + hand.move_clearance,
                max(g.t_max for g in gs) - hand.pad_height / 2,
            )
        return w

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
            fb = sp.face_st_box(gid, side)
            for goal in p.goals_on(face.id):
                a, b = (fb[1], fb[3]) if fb is not None else face.extent(g.normal_h)
                pts = p.obj.region_3d(goal) @ g.normal_h
                ga, gb = float(pts.min()), float(pts.max())
                if fb is not None:
                    lo = ga + h / 2 if ga > a + 1e-9 else -INF
                    hi = gb - h / 2 if gb < b - 1e-9 else INF
                    if lo <= hi + 1e-12:
                        ivs.append((lo, hi))
                else:  # the band's reach varies along the face: test the lattice heights
                    ivs += self._strip_intervals(gid, side, goal)
            per_side.append(ivs)
        faces_ok = all(self.p.goals_on(g.face(side)) for side in SIDES)
        out = []
        for (l1, h1), (l2, h2) in product(*per_side):
            lo, hi = max(l1, l2), min(h1, h2)
            if lo <= hi + 1e-12:
                out.append((lo, hi))
        return faces_ok, out

    def _goal_pair_exists(self, gid: int) -> bool:
        """Whether some lattice pair (d_left, d_right) in the hand's range puts both contacts'
        distal extents inside goals and has finger angles within the joint limits: every
        state the search reaches has them, so without such a pair no goal state exists at
        this grasp (rectangular faces only; True where that is not known)."""
        v = self.pair_cache.get(gid)
        if v is None:
            v = True
            p, lat = self.p, self.p.lattice
            ivs = [self._d_intervals(gid, side) for side in SIDES]
            if self.workspace and not p.hand.actuated and all(iv is not None for iv in ivs):
                tol = p.goal_tol * p.hand.finger_length
                lo, hi = p.hand.d_bounds
                ds = [
                    [d for d in lat.values(gid, f"d_{side}", lo, hi)
                     if any(a - tol <= d <= b + tol for a, b in iv)]  # type: ignore[union-attr]
                    for side, iv in zip(SIDES, ivs, strict=True)
                ]
                v = any(p.space.angles(gid, dl, dr, None, p.rules.closed_chain) is not None
                        for dl in ds[0] for dr in ds[1])
            self.pair_cache[gid] = v
        return v

    def _strip_intervals(self, gid: int, side: str, goal) -> list[tuple[float, float]]:
        """For faces that are not rectangles in the hand's axes: the runs of lattice heights t
        at which the part of the contact every d in [d_min, d_max] shares (the pad band over
        the face's first L_f - d_max along distal) lies inside the goal, up to the goal test's
        tolerance. A necessary condition for the contact to be inside it."""
        p, sp = self.p, self.p.space
        hand, g = p.hand, sp.grasps[gid]
        L, h = hand.finger_length, hand.pad_height
        strip = L - hand.d_max
        if strip <= 1e-9 or not any(c.name == "workspace" for c in p.constraints):
            return [(-INF, INF)]
        face = p.obj.faces[g.face(side)]
        a, b = face.extent(g.normal_h)
        s0 = sp.proximal_edge(gid, side)
        tol_area = p.goal_tol * L * h
        runs: list[tuple[float, float]] = []
        cur: list[float] = []
        for t in p.lattice.values(gid, "t", a - h / 2, b + h / 2) + [INF]:
            ok = False
            if t != INF:
                band = sp._face_poly(gid, side, box(s0, t - h / 2, s0 + strip, t + h / 2))
                part = band.intersection(face.polygon)
                ok = part.is_empty or part.difference(goal.polygon).area <= tol_area
            if ok:
                cur.append(t)
            elif cur:
                runs.append((cur[0], cur[-1]))
                cur = []
        return runs

    def _routes(self, bid: int, i: int, j: int) -> list[tuple[int, float, float]]:
        """(rotations, d_left shift, d_right shift) of every walk along the belt from position
        i to j with at most MAX_WALK rotations (the fewest rotations for each distinct shift),
        plus one (MAX_WALK + 1, nan, nan) standing for all longer walks. On the lattice a
        rotation shifts d by a known amount (ccw: d_left += l, d_right -= l, then the snap),
        whatever slides come between."""
        key = (bid, i, j)
        if key in self.route_cache:
            return self.route_cache[key]
        sccw, scw = self.shifts[bid]
        m = len(self.belts[bid])
        allowed = self.allowed[bid]
        out: list[tuple[int, float, float]]
        if sccw is None or scw is None:
            k = self._fewest_rotations(bid, i, j)
            out = [] if k is None else [(k, 0.0, 0.0) if k == 0 else (k, math.nan, math.nan)]
        else:
            best: dict[tuple[float, float], int] = {}
            frontier = {(i, 0.0, 0.0)}
            seen = set(frontier)
            for r in range(MAX_WALK + 1):
                for pos, shl, shr in frontier:
                    if pos == j:
                        best.setdefault((shl, shr), r)
                nxt = set()
                for pos, shl, shr in frontier:
                    a, b = sccw[pos], scw[pos]
                    for ok, n in (
                        (allowed[pos][0], ((pos + 1) % m, rnd(shl + a[0]), rnd(shr + a[1]))),
                        (allowed[pos][1], ((pos - 1) % m, rnd(shl + b[0]), rnd(shr + b[1]))),
                    ):
                        if ok and n not in seen:
                            seen.add(n)
                            nxt.add(n)
                frontier = nxt
            out = sorted(((r, sh[0], sh[1]) for sh, r in best.items()))
            far = self._fewest_rotations(bid, i, j)
            if far is not None:  # walks longer than MAX_WALK exist only if j is reachable
                out.append((MAX_WALK + 1, math.nan, math.nan))
        self.route_cache[key] = out
        return out

    def _first_walk(self, bid: int, i: int, j: int) -> float:
        r = self._routes(bid, i, j)
        return r[0][0] if r else INF

    def _fewest_rotations(self, bid: int, i: int, j: int) -> int | None:
        """Fewest rotations from belt position i to j over the rotations no constraint cuts
        whatever the state (None: j cannot be reached)."""
        m, allowed = len(self.belts[bid]), self.allowed[bid]
        dist, q = {i: 0}, deque([i])
        while q:
            pos = q.popleft()
            if pos == j:
                return dist[pos]
            for ok, n in ((allowed[pos][0], (pos + 1) % m), (allowed[pos][1], (pos - 1) % m)):
                if ok and m > 1 and n not in dist:
                    dist[n] = dist[pos] + 1
                    q.append(n)
        return None

    def __call__(self, s: GraspState, a: str | None, pa: str | None) -> float:
        v = self.h_cache.get(s)
        if v is None:
            v = self.h_disk.take((s.grasp, s.d_left, s.d_right, s.z))
            if v is MISSING:
                v = self._estimate(s)
                self.h_disk.dirty.add(s.grasp)
            self.h_cache[s] = v
        return v

    def __getstate__(self) -> dict:
        """For the disk cache: the estimates keyed by plain tuples (made into states only
        when a plan asks for them)."""
        st = {k: v for k, v in self.__dict__.items() if k not in ("h_cache", "h_disk")}
        st["h_disk"] = self.h_disk.derive({
            **self.h_disk, **{(s.grasp, s.d_left, s.d_right, s.z): v
                              for s, v in self.h_cache.items()}})
        return st

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.h_cache = {}

    def _estimate(self, s: GraspState) -> float:
        if self.p.is_goal(s):
            return 0.0
        bid, i = self._belt(s.grasp)
        belt = self.belts[bid]
        g = self.p.space.grasps[s.grasp]
        t = g.t_centre + s.z
        res = self.p.resolution
        # a pivot leaves the contacted faces as they are; with nothing allowed after it, the
        # faces must already hold goals and the pads must first rise to the pivot clearance
        piv_moves = self._moves(max(0.0, g.t_min + self.p.hand.pivot_clearance - t), res)
        pivot_branch = self.pivot + self.move * piv_moves if self.terminal_pivot else self.pivot
        best = INF if self.terminal_pivot else self.pivot
        # moves keep the pads within [t_min + clearance, t_max - pad/2] (MODEL.md §3) of the
        # grasp they start from; rotations keep the pads' height t. Outside that window on
        # every grasp of the belt no move is ever possible: t stays as it is (until a pivot).
        move_lo, move_hi = self._move_window(bid)
        tol_t = self.p.goal_tol * self.p.hand.pad_height
        frozen = t < move_lo - 1e-9 or t > move_hi + 1e-9
        # nearest grasps first: a low `best` early lets the farther ones stop sooner (the
        # minimum, and so h, is the same in any order)
        order = self.order_cache.get((bid, i))
        if order is None:
            order = self.order_cache[(bid, i)] = sorted(
                range(len(belt)), key=lambda q: self._first_walk(bid, i, q))
        for j in order:
            gj = belt[j]
            if gj not in self.cache:
                self.cache[gj] = self._z_intervals(gj)
            faces_ok, ivs = self.cache[gj]
            if not faces_ok:
                continue
            if not self._goal_pair_exists(gj):
                ivs = []  # no goal state at gj at all: only a pivot can end the plan here
            # fewest moves into a height band that fits goals on both fingers (no pivot); a
            # contact may stick out of its goal by the goal test's tolerance (tol_t)
            moves = INF
            for lo, hi in ivs:
                lo, hi = lo - tol_t, hi + tol_t
                if lo - 1e-9 <= t <= hi + 1e-9:
                    moves = 0
                    break
                lo, hi = max(lo, move_lo), min(hi, move_hi)
                if frozen or lo > hi + 1e-9:
                    continue
                # moves step t along the lattice: the band must hold a lattice height
                moves = min(moves, self._steps_into(t, lo, hi))
            landings = self._landings(gj) if self.terminal_pivot else None
            # what any route to gj costs at least besides its rotations (slides are >= 0)
            floor = min(self.pivot if landings is not None else pivot_branch, self.move * moves)
            for k, shl, shr in self._routes(bid, i, j):  # sorted by rotations
                if self.rot * k + floor >= best:
                    break
                known = not math.isnan(shl)
                dl = rnd(s.d_left + shl) if known else s.d_left
                dr = rnd(s.d_right + shr) if known else s.d_right
                # the pads must also slide into the goals' distal extent at grasp gj
                slides = self._slides(GraspState(gj, dl, dr, s.z)) if known else 0.0
                here = pivot_branch
                if landings is not None:
                    key = (gj, round(t, 9), (dl, dr) if known else None)
                    if key not in self.pivot_cache:
                        self.pivot_cache[key] = self._pivot_bound(
                            landings, t, key[2], None if frozen else (move_lo, move_hi)
                        )
                    here = self.pivot_cache[key]
                if moves < INF:
                    here = min(here, self.move * moves + slides)
                best = min(best, self.rot * k + here)
        return best

    def _landings(self, gid: int) -> dict[float, tuple[list[float], list[float]]]:
        """For each pad height t on the lattice from which a pivot at grasp `gid` can put both
        contacts inside goals: the d_left values that land the left contact and the d_right
        values that land the right one (for some d_left). Every state the search expands is on
        the lattice of its grasp (vftwin/model/lattice.py), so these lists are exhaustive."""
        if gid in self.landing_cache:
            return self.landing_cache[gid]
        out: dict[float, tuple[list[float], list[float]]] = {}
        p, sp, lat = self.p, self.p.space, self.p.lattice
        hand, g = p.hand, sp.grasps[gid]
        tol = 1 - p.goal_tol
        t_lo = g.t_min + hand.pivot_clearance
        ts = lat.values(gid, "t", t_lo - 1e-9, g.t_max + 1e-9)
        dls = lat.values(gid, "d_left", *hand.d_bounds)
        drs = lat.values(gid, "d_right", *hand.d_bounds)
        for t in ts:
            z = rnd(t - g.t_centre)
            left, centres = [], {}
            for d in dls:
                r = sp.pivoted(GraspState(gid, d, d, z))
                if r is None:
                    continue
                new = r[0]
                if p.overlap(new.grasp, "left", new.d_left, new.z) >= tol:
                    left.append(d)
                c = sp.contact(gid, "left", d, z)
                centres.setdefault(_centre_key(c), d)  # the right result depends on it only
            if not left:
                continue
            right = set()
            for dl in centres.values():
                for d in drs:
                    r = sp.pivoted(GraspState(gid, dl, d, z))
                    if (
                        r is not None
                        and p.overlap(r[0].grasp, "right", r[0].d_right, r[0].z) >= tol
                    ):
                        right.add(d)
            if right:
                out[round(t, 9)] = (left, sorted(right))
        self.landing_cache[gid] = out
        return out

    def _pivot_bound(
        self,
        landings: dict[float, tuple[list[float], list[float]]],
        t: float,
        d: tuple[float, float] | None,
        window: tuple[float, float] | None,
    ) -> float:
        """25 + the fewest moves to a height from which a pivot lands both contacts in goals,
        plus (when d on arrival is known) the fewest slides of both pads to landing values.
        Moves reach only heights within the move `window` (None: no move is possible)."""
        res, best = self.p.resolution, INF
        slide = self.p.step_costs["slide"]
        for tt, (dls, drs) in landings.items():
            if abs(tt - t) > 1e-9 and (
                window is None or not window[0] - 1e-9 <= tt <= window[1] + 1e-9
            ):
                continue
            c = self.move * self._moves(abs(tt - t), res)
            if d is not None:
                c += (self._nearest(dls, d[0]) + self._nearest(drs, d[1])) * slide
            best = min(best, c)
        return self.pivot + best

    def _slides(self, s: GraspState) -> float:
        """Fewest slide steps putting each pad's distal extent inside a goal's (rectangular
        faces only; 0 where the face is not rectangular in the hand's axes)."""
        return self._slides_one(s.grasp, "left", s.d_left) + self._slides_one(
            s.grasp, "right", s.d_right
        )

    def _d_intervals(self, gid: int, side: str) -> list[tuple[float, float]] | None:
        """The d values (intervals) that keep this pad's distal extent within some goal."""
        key = (gid, side)
        if key not in self.d_iv_cache:
            p, sp, g = self.p, self.p.space, self.p.space.grasps[gid]
            face = p.obj.faces[g.face(side)]
            ivs: list[tuple[float, float]] | None = None
            fb = sp.face_st_box(gid, side)
            if fb is not None:
                L = p.hand.finger_length
                a = sp.proximal_edge(gid, side)  # where d counts from
                a0, b = fb[0], fb[2]  # the face's (inscribed) box along distal
                ivs = []
                for goal in p.goals_on(face.id):
                    pts = p.obj.region_3d(goal) @ g.distal
                    ga, gb = float(pts.min()), float(pts.max())
                    # contact spans [a0, min(a - d + L, b)]: it must lie within [ga, gb]
                    lo = a + L - gb if gb < b - 1e-9 else -INF  # d >= lo keeps the tip end in
                    hi = a0 - ga if ga > a0 + 1e-9 else INF  # d <= hi keeps the proximal end in
                    if lo <= hi + 1e-12:
                        ivs.append((lo, hi))
                # ivs == []: no goal on this face fits the contact's distal extent at all
            self.d_iv_cache[key] = ivs
        return self.d_iv_cache[key]

    def _slides_one(self, gid: int, side: str, d: float) -> float:
        key = (gid, side, d)
        v = self.slide_cache.get(key)
        if v is None:
            ivs = self._d_intervals(gid, side)
            v = 0.0
            if ivs is not None:  # slides step d along the lattice: a grid value must fit
                tol = self.p.goal_tol * self.p.hand.finger_length
                v = min((self._steps_into(d, lo - tol, hi + tol) for lo, hi in ivs), default=INF)
                v *= self.p.step_costs["slide"]
            self.slide_cache[key] = v
        return v

    def _nearest(self, xs: list[float], x: float) -> int:
        """Fewest resolution steps from x to a value of the sorted list xs."""
        i = bisect.bisect_left(xs, x)
        best = INF
        for k in (i - 1, i):
            if 0 <= k < len(xs):
                best = min(best, self._moves(abs(xs[k] - x), self.p.resolution))
        return best  # type: ignore[return-value]

    def _steps_into(self, x: float, lo: float, hi: float) -> float:
        """Fewest resolution steps from x to a value x + k res within [lo, hi] (inf: none)."""
        res = self.p.resolution
        k_lo = math.ceil((lo - x) / res - 1e-6) if lo > -INF else -(10**9)
        k_hi = math.floor((hi - x) / res + 1e-6) if hi < INF else 10**9
        if k_lo > k_hi:
            return INF
        return k_lo if k_lo > 0 else (-k_hi if k_hi < 0 else 0)

    @staticmethod
    def _moves(dist: float, res: float) -> int:
        return math.ceil(dist / res - 1e-6) if dist > 0 else 0


def _centre_key(c) -> tuple[float, float] | None:
    if c.area <= 0:
        return None
    if c.st_box is not None:
        b = c.st_box
        return (round(b[0] + b[2], 9), round(b[1] + b[3], 9))
    x, y = c.polygon.centroid.coords[0]
    return (round(x, 9), round(y, 9))


@hookimpl
def vftwin_register_heuristics(register) -> None:
    register(Unfold())
    register(Paper())
    register(Zero())
