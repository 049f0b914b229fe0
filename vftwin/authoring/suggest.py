"""Help for a new object's first task (issue 28): which face pairs the hand can hold at all,
and which start grasps make a task with given goals feasible (`vftwin tasks suggest`).

* `holdable_pairs`: for each face with an opposite face, whether some offsets `d_left`,
  `d_right` on the hand's grid close the chain within the joint limits (the width the hand
  can span); `objects new` prints it and warns when no side face (normal across the
  extrusion axis z) can be held.
* `suggest`: candidates from every holdable face, each distal direction along one of its edges
  (both senses), a grid of `d` (both fingers equal) and of `z` (the pad-height rule's range,
  vftwin/model/start_checks.py), each checked as `plan` checks a start and then planned with
  the planner's API under a small time limit. Feasible ones come back cheapest first; faces
  none of whose candidates is feasible come back with the reason (the start check's, or the
  planner's one line, vftwin/planner/explain.py). A start already at the goals is left out
  (a task with nothing to do).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vftwin.authoring.describe import edge_directions
from vftwin.errors import InfeasibleError, InputError
from vftwin.model.hand import Hand
from vftwin.model.kinematics import any_angles
from vftwin.model.objects import ObjectModel, StartGrasp, Task
from vftwin.model.start_checks import opposite_within_tol

SIDE_AXIS = np.array([0.0, 0.0, 1.0])  # authored prisms are extruded along the object's z
SIDE_TOL = 1e-6  # |normal . z| below which a face is a side face
D_STEP = 0.005  # m: the grid of d the holdability check tries
Z_STEP = 0.01  # m: the default grid of z candidates
DEFAULT_D = (0.04, 0.07, 0.10)  # m: default d candidates (both fingers)


@dataclass(frozen=True)
class PairHold:
    """Whether the hand can hold the object between `faces` (the left face first)."""

    faces: tuple[str, str | None]
    width: float | None  # m
    side: bool  # both faces are side faces (normal across z)
    holdable: bool
    reason: str | None  # why not, when not holdable

    def as_dict(self) -> dict[str, Any]:
        return {"faces": list(self.faces), "width": self.width, "side": self.side,
                "holdable": self.holdable, "reason": self.reason}


def is_side_face(obj: ObjectModel, face: str) -> bool:
    return abs(float(obj.faces[face].normal @ SIDE_AXIS)) < SIDE_TOL


def span_reason(hand: Hand, width: float) -> str | None:
    """Why no d_left, d_right on a D_STEP grid of [d_min, d_max] closes the chain around an
    object `width` wide within the joint limits, or None when one does."""
    n = max(1, int(round((hand.d_max - hand.d_min) / D_STEP)))
    ds = [hand.d_min + (hand.d_max - hand.d_min) * i / n for i in range(n + 1)]
    for dl in ds:
        for dr in ds:
            if any_angles(hand, round(dl, 9), round(dr, 9), width) is not None:
                return None
    return (f"no finger angles within the joint limits hold it {width * 1e3:.1f} mm wide at any "
            f"d in [{hand.d_min * 1e3:.0f}, {hand.d_max * 1e3:.0f}] mm (palm "
            f"{hand.palm_width * 1e3:.0f} mm)")


def holdable_pairs(obj: ObjectModel, hand: Hand) -> list[PairHold]:
    """Every face pair (each pair once, and each face without an opposite one) with whether
    the hand can hold it and why not."""
    out: list[PairHold] = []
    seen: set[str] = set()
    for fid in obj.faces:
        if fid in seen:
            continue
        opp = opposite_within_tol(obj, fid)
        seen.add(fid)
        if opp is None:
            out.append(PairHold((fid, None), None, is_side_face(obj, fid), False,
                                "no parallel face with the opposing normal"))
            continue
        seen.add(opp)
        f, o = obj.faces[fid], obj.faces[opp]
        width = float((f.centroid - o.centroid) @ f.normal)
        why = span_reason(hand, width)
        out.append(PairHold((fid, opp), round(width, 9), is_side_face(obj, fid)
                            and is_side_face(obj, opp), why is None, why))
    return out


def hold_summary(pairs: Sequence[PairHold]) -> tuple[str, str | None]:
    """(one line naming the pairs the hand can hold, a warning when no side face can be held
    or None)."""
    ok = [p for p in pairs if p.holdable]
    line = "the hand can hold face pairs " + (
        ", ".join(f"{a}-{b}" for a, b in (p.faces for p in ok)) if ok else "none")
    bad = [p for p in pairs if not p.holdable and p.faces[1] is not None]
    if bad:
        line += "; not " + ", ".join(f"{p.faces[0]}-{p.faces[1]} ({p.reason})" for p in bad)
    sides = [p for p in pairs if p.side]
    if not sides or any(p.holdable for p in sides):
        return line, None
    why = "; ".join(f"face {p.faces[0]}: {p.reason}" if p.faces[1] is None
                    else f"{p.faces[0]}-{p.faces[1]}: {p.reason}" for p in sides)
    return line, ("warning: the hand can hold none of the side faces (normal across z): "
                  f"{why}; tasks can start only on the end faces")


def hold_report(obj: ObjectModel, hand_name: str = "reference"
                ) -> tuple[list[dict[str, Any]], str, str | None]:
    """What `objects new` says: (the pairs as dicts, the line, the warning or None)."""
    from vftwin.model.hand import load_hand

    pairs = holdable_pairs(obj, load_hand(hand_name))
    line, warn = hold_summary(pairs)
    return [p.as_dict() for p in pairs], f"{line} ({hand_name} hand)", warn


@dataclass
class Candidate:
    """A start grasp tried by `suggest`, and what the planner said."""

    start: StartGrasp
    status: str = ""  # solved | infeasible | partial | refused | at_goal
    cost: float | None = None
    steps: int | None = None
    reason: str | None = None
    time_s: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        s = self.start
        return {"left_face": s.left_face, "right_face": s.right_face, "distal": list(s.distal),
                "d_left": s.d_left, "d_right": s.d_right, "z": s.z, "status": self.status,
                "cost": self.cost, "steps": self.steps, "reason": self.reason,
                "time_s": round(self.time_s, 3)}


@dataclass
class Suggestion:
    feasible: list[Candidate]  # cheapest first
    ruled_out: dict[str, str]  # "left-right" face pair (or a face) -> why no start works there
    tried: int
    planned: int
    skipped: int  # candidates left unplanned past max_plans
    tried_all: list[Candidate] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {"feasible": [c.as_dict() for c in self.feasible], "ruled_out": self.ruled_out,
                "tried": self.tried, "planned": self.planned, "skipped": self.skipped}


def z_range(space: Any, gid: int) -> tuple[float, float]:
    """[lowest, highest] z the pad-height rule allows on grasp `gid`."""
    g = space.grasps[gid]
    h = space.hand.pad_height
    need = g.height / 2 if g.height < h else h / 2
    return g.t_min + need - g.t_centre, g.t_max - g.t_centre


def z_grid(lo: float, hi: float, step: float = Z_STEP) -> list[float]:
    """z from `lo` to `hi` (both in) every `step`, on the step's multiples where inside."""
    if hi < lo:
        return []
    out = [round(lo, 6)]
    k = math.floor(lo / step + 1e-9) + 1
    while k * step < hi - 1e-9:
        out.append(round(k * step, 6))
        k += 1
    if hi - out[-1] > 1e-6:
        out.append(round(hi, 6))
    return out


def _distal_key(v: Sequence[float]) -> tuple[float, ...]:
    return tuple(float(round(float(x), 9)) + 0.0 for x in v)


def candidates(obj: ObjectModel, hand: Hand, d_values: Sequence[float],
               z_values: Sequence[float] | None) -> tuple[list[Candidate], dict[str, str]]:
    """The candidate starts (unchecked) and the faces ruled out before planning."""
    from vftwin.model.grasp import GraspSpace

    space = GraspSpace(obj, hand)
    out: list[Candidate] = []
    per_grasp: list[list[Candidate]] = []
    ruled: dict[str, str] = {}
    for p in holdable_pairs(obj, hand):
        a, b = p.faces
        if not p.holdable:
            ruled[a if b is None else f"{a}-{b}"] = str(p.reason)
            continue
        assert b is not None
        for left, right in ((a, b), (b, a)):
            for distal in edge_directions(obj.faces[left]):
                dv = _distal_key(distal)
                gid = space.grasp_id(left, np.asarray(dv))
                zs = list(z_values) if z_values is not None else z_grid(*z_range(space, gid))
                per_grasp.append([
                    Candidate(StartGrasp(left, right, dv, float(d), float(d), float(z)))
                    for z in zs for d in d_values])
    # round robin over the grasps: a --max-plans cut leaves no grasp untried
    for k in range(max((len(x) for x in per_grasp), default=0)):
        out.extend(x[k] for x in per_grasp if k < len(x))
    return out, ruled


def suggest(obj: ObjectModel, goals: Sequence[str], hand: Hand, *,
            d_values: Sequence[float] = DEFAULT_D, z_values: Sequence[float] | None = None,
            time_limit: float = 2.0, max_plans: int = 400, model: str | None = None,
            keep: int | None = None) -> Suggestion:
    """Start grasps from which the task (these goal regions of `obj`) is feasible, cheapest
    first (module docstring). `max_plans` bounds how many candidates are planned (those past
    it are counted in `skipped`); `keep`: how many feasible ones to return (None: all)."""
    from vftwin.planner.problem import build_problem
    from vftwin.planner.settings import DEFAULTS

    if not goals:
        raise InputError("give at least one --goal REGION")
    missing = [g for g in goals if g not in obj.regions]
    if missing:
        raise InputError(f"goal region(s) {', '.join(missing)} not defined on {obj.name} "
                         f"(regions: {', '.join(obj.regions) or 'none'})")
    for d in d_values:
        if not hand.d_in_range(d):
            raise InputError(f"--d {d} is outside the hand's range [{hand.d_min}, "
                             f"{hand.d_max}] m")
    if time_limit <= 0:
        raise InputError(f"--time-limit must be > 0 s, got {time_limit}")
    cands, ruled = candidates(obj, hand, d_values, z_values)
    # per face pair: the first reason each of its candidates failed with
    why_pair: dict[str, str] = {}
    ok_pairs: set[str] = set()
    planned = skipped = 0
    for c in cands:
        pair = f"{c.start.left_face}-{c.start.right_face}"
        if planned >= max_plans:
            c.status, c.reason = "skipped", f"past --max-plans {max_plans}"
            skipped += 1
            continue
        task = Task(obj.name, "_suggest", c.start, tuple(dict.fromkeys(goals)))
        t0 = time.perf_counter()
        try:
            p = build_problem(obj, task, hand, model=model or DEFAULTS.model)
            p.check_start(where=f"start {c.start.left_face}/{list(c.start.distal)}")
        except InfeasibleError as e:
            c.status, c.reason = "refused", str(e)
            why_pair.setdefault(pair, c.reason)
            continue
        if p.is_goal(p.start):
            c.status, c.reason = "at_goal", "the start is already at the goals"
            ok_pairs.add(pair)
            continue
        planned += 1
        c.status, c.cost, c.steps, c.reason = _plan(p, time_limit)
        c.time_s = time.perf_counter() - t0
        if c.status == "solved":
            ok_pairs.add(pair)
        else:
            why_pair.setdefault(pair, c.reason or c.status)
    for pair, why in why_pair.items():
        if pair not in ok_pairs:
            ruled[pair] = why
    feasible = sorted((c for c in cands if c.status == "solved"),
                      key=lambda c: (c.cost, c.steps, c.start.z, abs(c.start.d_left - 0.07)))
    if keep is not None:
        feasible = feasible[:keep]
    return Suggestion(feasible, ruled, len(cands), planned, skipped, cands)


def _plan(problem: Any, time_limit: float) -> tuple[str, float | None, int | None, str | None]:
    """(status, cost, steps, reason) of planning `problem` under `time_limit`."""
    from vftwin.planner import explain
    from vftwin.planner.api import solve

    r = solve(problem, time_limit=time_limit)
    if r.status == "solved":
        return "solved", float(r.cost), len(r.actions), None
    if r.status == "infeasible":
        explain.explain(problem, r)
        return "infeasible", None, None, r.message or "infeasible"
    return r.status, None, None, f"no plan within {time_limit:g} s ({r.status})"
