"""The planner's model of a regrasp.

The object stands on the table on the face under it (the one facing -n_h). The hand lets go,
rises clear of it, turns about the vertical (the hand normal) to the next face pair whose
normals are horizontal (ccw: the smallest positive turn, cw: the smallest negative one; 90 deg
on a box), comes down and grasps again: the pads keep their height above the table, and both
pads grasp as deep as they held the object before (the mean d, on the resolution lattice).
The object does not move: only the grasp changes, so new faces come within reach that no
rotation about the hand normal reaches (a rotation would need the fingers past their limits).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from vftwin.model.grasp import GraspState, rnd

EPS = 1e-9
REGRASP_COST = 30.0  # a pick-and-place of the object: more than a pivot (25), the dearest built-in


@dataclass(frozen=True)
class Regrasp:
    name: str
    ccw: bool  # the hand turns counter-clockwise about the hand normal (seen from above)
    family: str = "regrasp"
    reference_cost: float = REGRASP_COST
    per_metre: bool = False

    def cost(self, problem: Any) -> float:
        return problem.step_costs[self.family]

    def turn(self, problem: Any, state: GraspState) -> tuple[str, float] | None:
        """(new left face, signed turn about n_h, rad) or None when no face pair is there."""
        obj, g = problem.obj, problem.space.grasps[state.grasp]
        nh, n_left = g.normal_h, obj.faces[g.left_face].normal
        best: tuple[str, float] | None = None
        for fid, f in obj.faces.items():
            if abs(float(f.normal @ nh)) > 1e-6 or obj.opposite_face(fid) is None:
                continue
            ang = math.atan2(float(np.cross(n_left, f.normal) @ nh), float(n_left @ f.normal))
            if abs(ang) < 1e-6 or abs(abs(ang) - math.pi) < 1e-6 or (ang > 0) != self.ccw:
                continue  # the same pair (as it is or mirrored), or the other way round
            if best is None or abs(ang) < abs(best[1]):
                best = (fid, ang)
        return best

    def successor(self, problem: Any, state: GraspState) -> GraspState | None:
        obj, sp, hand = problem.obj, problem.space, problem.hand
        g = sp.grasps[state.grasp]
        if obj.face_with_normal(-g.normal_h) is None:
            return None  # nothing flat to stand on: it cannot be put down
        t = g.t_centre + state.z  # pad centre along n_h, object frame
        if t - hand.pad_height / 2 < g.t_min - EPS or t + hand.pad_height / 2 > g.t_max + EPS:
            return None  # the pads on the object, clear of the table (as a start grasp)
        turn = self.turn(problem, state)
        if turn is None:
            return None
        fid, _ = turn
        n = obj.faces[fid].normal
        gid = sp.grasp_id(fid, np.cross(n, g.normal_h))
        ng = sp.grasps[gid]
        # the hand grasps again as deep as it held the object (the mean of the two d), on the
        # resolution lattice
        res = problem.resolution
        d = round(0.5 * (state.d_left + state.d_right) / res) * res
        new = GraspState(gid, rnd(d), rnd(d), rnd(t - ng.t_centre))
        if problem.angles(new) is None:
            return None
        return new

    def command(self, problem: Any, before: GraspState, after: GraspState) -> dict[str, Any]:
        turn = self.turn(problem, before)
        ang = turn[1] if turn else 0.0
        a = problem.angles(after) or (0.0, 0.0)
        return {
            "pads": {"left": "high", "right": "high"},
            "control": {"left": "position", "right": "torque"},
            "finger_angles": {"left": round(a[0], 6), "right": round(a[1], 6)},
            "arm": {"motion": "custom", "table_contact": True,
                    "description": "regrasp: put the object down, turn the hand, grasp again"},
            "params": {
                "turn_axis": "hand_normal",
                "turn_angle": round(ang, 6),
                "turn_angle_deg": round(math.degrees(ang), 3),
                "open": 0.3,  # rad each finger opens to let go
                "clearance": 0.01,  # m above the object's top while the hand turns
            },
        }


REGRASPS = (Regrasp("regrasp_ccw", ccw=True), Regrasp("regrasp_cw", ccw=False))


@dataclass(frozen=True)
class UnfoldRegrasp:
    """unfold, capped at the regrasp's cost: a plan that regrasps costs at least that much, a
    plan that does not is bounded by unfold, so min(unfold, regrasp) stays admissible."""

    name: str = "unfold-regrasp"
    description: str = ("min(unfold, cost of one regrasp): admissible with the built-in "
                        "primitives and vftwin-regrasp's")
    admissible: bool = True

    def make(self, problem: Any):
        from vftwin.plugins import registry

        unfold = registry().get("heuristic", "unfold").make(problem)
        cap = problem.step_costs.get("regrasp", math.inf)

        def h(s: Any, a: str | None, pa: str | None) -> float:
            return min(unfold(s, a, pa), cap)

        return h

    def unmet_assumptions(self, primitives: Any, constraints: Any) -> list[str]:
        from vftwin.plugins import registry

        unfold = registry().get("heuristic", "unfold")
        others = [p for p in primitives if getattr(p, "family", "") != "regrasp"]
        return list(unfold.unmet_assumptions(others, constraints))
