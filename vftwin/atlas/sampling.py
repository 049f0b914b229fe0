"""Lattice states of one object and hand, the model's verdict on each primitive there, and the
one-step plan document the twin executes for a sample.

States come from seeded random walks through the planner's own transition model (its
`Problem`, primitives and constraints), started at the object's task starts and at grid
states of every grasp of a parallel face pair. A state is kept when the twin can be asked to
hold it: both fingers within the workspace, both pads on their faces with at least the
minimum contact area, finger angles within the joint limits, and the pads above the table.

For a primitive the model refuses, the command sent anyway is the primitive's own successor
and command computed with the hand's joint limits, workspace and clearances lifted and no
constraints (`UNCHECKED`); the twin's joints keep their real limits.
"""

from __future__ import annotations

import dataclasses
import math
import random
from dataclasses import dataclass
from typing import Any

import numpy as np

from vftwin.errors import InputError, VftwinError
from vftwin.model.geometry import key, unit
from vftwin.model.grasp import SIDES, GraspState, rnd
from vftwin.model.hand import Hand
from vftwin.model.kinematics import closed_chain_angles
from vftwin.model.objects import ObjectModel, StartGrasp, Task, object_from_spec
from vftwin.model.rules import DEFAULT_MODEL
from vftwin.planner.planfile import build_plan, snapshot
from vftwin.planner.problem import build_problem
from vftwin.planner.search import SearchResult
from vftwin.planner.settings import RESOLUTION
from vftwin.plugin_types import Primitive
from vftwin.schemas.plan import PlanFile
from vftwin.twin.plan_check import check_plan

ATLAS_TASK = "atlas"
PLACEHOLDER_GOAL = "atlas_placeholder"
UNCHECKED = ("the primitive's own successor and command with the hand's joint limits, "
             "workspace and clearances lifted and no constraints (pivot: the pivoted state; "
             "move: z one resolution step along the hand normal); "
             "the twin keeps its real joint limits")
EPS = 1e-9


@dataclass(frozen=True)
class Sample:
    """One lattice state and one primitive, with the model's verdict."""

    family: str
    primitive: str
    state: GraspState  # in the model problem's grasp space
    feasible: bool
    reason: str | None  # why the model refuses (None when feasible)


def with_goal(obj: ObjectModel) -> ObjectModel:
    """`obj` itself when it has a task; otherwise a copy with one placeholder goal region
    (a plan names at least one goal; the atlas measures landing, not overlap)."""
    if obj.tasks:
        return obj
    spec = dict(obj.spec)
    fid = sorted(obj.faces)[0]
    poly = [[rnd(x), rnd(y)] for x, y in list(obj.faces[fid].polygon.exterior.coords)[:-1]]
    spec["regions"] = {**(spec.get("regions") or {}), PLACEHOLDER_GOAL: {"face": fid,
                                                                        "polygon": poly}}
    return object_from_spec(spec, obj.folder, where=f"object {obj.name} (atlas copy)")


def seed_grasps(obj: ObjectModel) -> list[tuple[str, np.ndarray]]:
    """(left face, distal) of every grasp whose distal runs along an edge of the left face,
    for each face with a parallel opposite face."""
    out: list[tuple[str, np.ndarray]] = []
    seen: set[tuple] = set()
    for fid, f in sorted(obj.faces.items()):
        if obj.opposite_face(fid) is None:
            continue
        v = f.vertices
        for i in range(len(v)):
            e = v[(i + 1) % len(v)] - v[i]
            if np.linalg.norm(e) < 1e-6:
                continue
            for u in (unit(e), -unit(e)):
                k = (fid, key(u))
                if k not in seen:
                    seen.add(k)
                    out.append((fid, u))
    return out


class Lattice:
    """The model problem of an object and hand, its relaxed twin for unchecked commands, and
    the samples."""

    def __init__(self, obj: ObjectModel, hand: Hand, resolution: float = RESOLUTION,
                 model: str = DEFAULT_MODEL) -> None:
        self.obj = with_goal(obj)
        self.hand = hand
        task = self._task()
        self.problem = build_problem(self.obj, task, hand, resolution=resolution, model=model)
        relaxed = dataclasses.replace(hand, theta_left_max=math.pi - 1e-3, theta_right_min=1e-3,
                                      d_min=0.0, d_max=hand.finger_length,
                                      move_clearance=-1.0, pivot_clearance=-1.0)
        self.relaxed = build_problem(self.obj, task, relaxed, resolution=resolution, model=model)
        self.relaxed.constraints = []
        self.primitives: list[Primitive] = list(self.problem.primitives)
        self._plans: dict[Sample, PlanFile | None] = {}
        self.why_not: dict[Sample, str] = {}  # why a sample has no plan

    def _task(self) -> Task:
        obj = self.obj
        if obj.tasks:
            t = obj.tasks[sorted(obj.tasks)[0]]
            return Task(obj.name, ATLAS_TASK, t.start, t.goals)
        grasps = seed_grasps(obj)
        if not grasps:
            raise InputError("no pair of parallel faces: the two-finger hand cannot grasp it",
                             f"object {obj.name}")
        fid, u = grasps[0]  # any grasp: the problem's task start is never a sample
        start = StartGrasp(fid, str(obj.opposite_face(fid)), tuple(float(x) for x in u),
                           self.hand.d_min, self.hand.d_min, 0.0)
        return Task(obj.name, ATLAS_TASK, start, (PLACEHOLDER_GOAL,))

    # -- states ---------------------------------------------------------------------------
    def holdable(self, s: GraspState) -> bool:
        """Can the twin be asked to hold `s` as a start grasp (see the module's text)?"""
        p, h = self.problem, self.hand
        g = p.space.grasps[s.grasp]
        for side in SIDES:
            if not (h.d_min - EPS <= s.d(side) <= h.d_max + EPS):
                return False
            if p.space.contact(s.grasp, side, s.d(side), s.z).area < p.min_contact_area:
                return False
        if g.t_centre + s.z - h.pad_height / 2 < g.t_min - EPS:
            return False  # the pads would reach into the table
        return p.angles(s) is not None

    def seeds(self, rng: random.Random, per_grasp: int = 4) -> list[GraspState]:
        p, h = self.problem, self.hand
        out: list[GraspState] = []
        for t in self.obj.tasks.values():
            try:
                s = p.space.start_state(t.start)
            except VftwinError:
                continue
            if self.holdable(s):
                out.append(s)
        res = p.resolution
        ds = [rnd(h.d_min + i * res) for i in range(int((h.d_max - h.d_min) / res + EPS) + 1)]
        for fid, u in seed_grasps(self.obj):
            try:
                gid = p.space.grasp_id(fid, u)
            except VftwinError:
                continue
            g = p.space.grasps[gid]
            k0 = math.ceil((g.t_min + h.pad_height / 2 - g.t_centre) / res - EPS)
            k1 = math.floor((g.t_max - g.t_centre) / res + EPS)
            zs = [rnd(k * res) for k in range(k0, k1 + 1)]
            if not zs:
                continue
            cands = [GraspState(gid, rng.choice(ds), rng.choice(ds), rng.choice(zs))
                     for _ in range(per_grasp * 8)]
            out += [s for s in cands if self.holdable(s)][:per_grasp]
        return out

    def verdict(self, prim: Primitive, s: GraspState) -> tuple[GraspState | None, str | None]:
        """The model's successor and, when it refuses, why (None: feasible)."""
        p = self.problem
        child = prim.successor(p, s)
        if child is None:
            return None, self.refusal(prim, s)
        for c in p.constraints:
            why = c.check(p, s, prim.name, child, None)
            if why:
                return child, f"constraint {c.name}: {why}"
        return child, None

    def refusal(self, prim: Primitive, s: GraspState) -> str:
        """Which of the model's own checks a refused successor fails, found by re-running it
        with the limits lifted."""
        raw = self.unchecked(prim, self._to_relaxed(s))
        if raw is None:
            return "no successor: the primitive has nowhere to go from here"
        h = self.hand
        bad = [f"d_{sd} = {raw.d(sd):.3f} m outside [{h.d_min}, {h.d_max}]" for sd in SIDES
               if not (h.d_min - EPS <= raw.d(sd) <= h.d_max + EPS)]
        if bad:
            return "workspace: " + ", ".join(bad)
        sp = self.relaxed.space
        g = sp.grasps[raw.grasp]
        off = sp.proximal_edge(g.id, "right") - sp.proximal_edge(g.id, "left")
        if closed_chain_angles(h, raw.d_left, raw.d_right, g.width, None, "reference", {},
                               off) is None:
            return "joint limits: no finger angles within them close the chain"
        if prim.family == "slide":
            return "joint limits: the chain that keeps the object on the high pad is outside them"
        return (f"{prim.family} rule: clearance above the table, pad on the object or "
                "engagement after a pivot (docs/model.md)")

    def unchecked(self, prim: Primitive, before: GraspState) -> GraspState | None:
        """The primitive's successor in the relaxed problem (`before` in its grasp space)."""
        prob = self.relaxed
        after = prim.successor(prob, before)
        if after is None and prim.family == "pivot":
            r = prob.space.pivoted(before)
            after = r[0] if r else None
        if after is None and prim.family == "move" and hasattr(prim, "sign"):
            after = GraspState(before.grasp, before.d_left, before.d_right,
                               rnd(before.z + int(prim.sign) * prob.resolution))
        return after

    def pool(self, rng: random.Random, walks: int = 60, max_len: int = 12) -> list[GraspState]:
        """Distinct holdable states visited by seeded random walks through the model."""
        seeds = self.seeds(rng)
        if not seeds:
            raise InputError("no start grasp the hand can hold was found",
                             f"object {self.obj.name}")
        seen: dict[GraspState, None] = {s: None for s in seeds}
        for _ in range(walks):
            s = rng.choice(seeds)
            for _ in range(rng.randint(0, max_len)):
                nxt = [c for c, why in (self.verdict(pr, s) for pr in self.primitives)
                       if c is not None and why is None]
                if not nxt:
                    break
                s = rng.choice(nxt)
                if self.holdable(s):
                    seen.setdefault(s, None)
        return list(seen)

    def samples(self, rng: random.Random, budget: int,
                families: list[str] | None = None) -> list[Sample]:
        """Up to `budget` samples per primitive family, half the model calls feasible and half
        it refuses (the other kind fills a shortfall)."""
        pool = self.pool(rng)
        fams = families or sorted({pr.family for pr in self.primitives})
        out: list[Sample] = []
        for fam in fams:
            feas: list[Sample] = []
            infeas: list[Sample] = []
            for pr in (x for x in self.primitives if x.family == fam):
                for s in pool:
                    _, why = self.verdict(pr, s)
                    smp = Sample(fam, pr.name, s, why is None, why)
                    (feas if why is None else infeas).append(smp)
            rng.shuffle(feas)
            rng.shuffle(infeas)
            # a refused sample counts only when its unchecked command exists
            infeas = self._executable(infeas, budget)
            n_f = min(len(feas), max(budget - len(infeas), (budget + 1) // 2))
            n_i = min(len(infeas), budget - n_f)
            out += feas[:n_f] + infeas[:n_i]
        return out

    def _executable(self, cands: list[Sample], n: int) -> list[Sample]:
        keep: list[Sample] = []
        for smp in cands:
            if len(keep) >= n:
                break
            if self.plan_for(smp) is not None:
                keep.append(smp)
        return keep

    # -- the plan the twin executes -------------------------------------------------------
    def _to_relaxed(self, s: GraspState) -> GraspState:
        g = self.problem.space.grasps[s.grasp]
        gid = self.relaxed.space.grasp_id(g.left_face, g.distal)
        return GraspState(gid, s.d_left, s.d_right, s.z)

    def plan_for(self, smp: Sample) -> PlanFile | None:
        """The one-step plan of a sample, or None when not even the unchecked
        successor exists (the primitive has nowhere to go from there)."""
        if smp not in self._plans:
            self._plans[smp] = self._plan(smp)
        return self._plans[smp]

    def _plan(self, smp: Sample) -> PlanFile | None:
        prim = next(p for p in self.primitives if p.name == smp.primitive)
        if smp.feasible:
            prob, before = self.problem, smp.state
            after = prim.successor(prob, before)
        else:
            prob, before = self.relaxed, self._to_relaxed(smp.state)
            after = self.unchecked(prim, before)
        if after is None:
            self.why_not[smp] = "no successor even with the limits lifted"
            return None
        res = SearchResult("solved", [prim.name], [before, after], float(prim.cost(prob)))
        if prob.angles(after) is None:  # a command without finger angles
            self.why_not[smp] = "no finger angles close the chain even without joint limits"
            return None
        plan = build_plan(prob, res, strategy="atlas", heuristic="none", weight=1.0)
        plan = plan.model_copy(update={
            "start": snapshot(self.problem, smp.state), "status": "solved",
            "message": ("one-step atlas plan: model feasible" if smp.feasible else
                        f"one-step atlas plan: model refuses ({smp.reason}); unchecked command")})
        if plan.steps[0].after.finger_angles is None:
            self.why_not[smp] = "no finger angles close the chain even without joint limits"
            return None
        try:
            check_plan(plan.to_json())  # what a schema cannot say (faces, the start grasp)
        except VftwinError as e:
            self.why_not[smp] = f"its plan is not a valid plan file: {e}"
            return None
        return plan


def state_record(lat: Lattice, s: GraspState) -> dict[str, Any]:
    g = lat.problem.space.grasps[s.grasp]
    return {"left_face": g.left_face, "right_face": g.right_face,
            "distal": [rnd(x) for x in g.distal], "d_left": s.d_left, "d_right": s.d_right,
            "z": s.z}
