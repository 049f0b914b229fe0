"""Pivoting about the contact normal with the object's edge on the table."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import SIDES, GraspState
from vftwin.planner.problem import Problem
from vftwin.plugins_builtin._common import command
from vftwin.plugins_builtin.reasons import clearance_reason, joint_limit_reason, mm, pad_height
from vftwin.schemas.plan import StepCommand

EPS = 1e-9


@dataclass(frozen=True)
class Pivot:
    name: str = "pivot"
    family: str = "pivot"
    reference_cost: float = 25.0
    per_metre: bool = False

    def cost(self, problem: Problem) -> float:
        return problem.step_costs[self.family]

    def landing(self, problem: Problem, state: GraspState) -> GraspState | None:
        """Where the model puts the object, before the lattice snap."""
        sp, hand = problem.space, problem.hand
        g = sp.grasps[state.grasp]
        if g.t_centre + state.z - g.t_min < hand.pivot_clearance - EPS:
            return None  # MODEL.md: needs z >= 6 cm - H/2
        r = sp.pivoted(state)
        return None if r is None else r[0]

    def successor(self, problem: Problem, state: GraspState) -> GraspState | None:
        sp, hand = problem.space, problem.hand
        raw = self.landing(problem, state)
        if raw is None:
            return None
        new = problem.snap(raw, self.name)
        ng = sp.grasps[new.grasp]
        for side in SIDES:
            lo, hi = problem.obj.faces[ng.face(side)].extent(ng.distal)
            if new.d(side) + (hi - lo) < hand.finger_length - EPS:
                return None  # MODEL.md: after it d + l_new >= L_f
        if problem.angles(new) is None:
            return None
        return new

    def blocked(self, problem: Problem, state: GraspState) -> str | None:
        """Why `successor` is None here: the clearance above the table, no corner to turn
        about, the turned face short of the fingertip, or the joint limits after it."""
        if self.successor(problem, state) is not None:
            return None
        sp, hand = problem.space, problem.hand
        need = hand.pivot_clearance
        if pad_height(problem, state)[0] < need - EPS:
            return clearance_reason(problem, "the pivot", state, need)
        raw = self.landing(problem, state)
        if raw is None:
            return "no pivot from this grasp: the left pad has no contact or the face no corner"
        new = problem.snap(raw, self.name)
        ng = sp.grasps[new.grasp]
        for side in SIDES:
            lo, hi = problem.obj.faces[ng.face(side)].extent(ng.distal)
            if new.d(side) + (hi - lo) < hand.finger_length - EPS:
                return (f"after the pivot d_{side} + l_new = {mm(new.d(side))} + "
                        f"{mm(hi - lo)} is short of the {mm(hand.finger_length)} finger "
                        "(the turned face must reach the fingertip)")
        return "after the pivot " + joint_limit_reason(problem, new)

    def command(self, problem: Problem, before: GraspState, after: GraspState) -> StepCommand:
        sp = problem.space
        g = sp.grasps[before.grasp]
        r = sp.pivoted(before)
        alpha = r[1] if r else 0.0
        cl = sp.contact(before.grasp, "left", before.d_left, before.z)
        face = problem.obj.faces[g.left_face]
        centre = face.to_3d([cl.polygon.centroid.coords[0]])[0] if cl.area > 0 else face.centroid
        return command(
            problem,
            after,
            ("low", "low"),
            ("position", "position"),
            {
                "motion": "pivot",
                "axis": "contact_normal",
                "angle": round(alpha, 6),
                "angle_deg": round(math.degrees(alpha), 3),
                "pivot_point": [round(float(x), 6) for x in centre],
                "direction": "top toward the palm (proximal edge on the table)",
                "stages": [
                    {"name": "rotate_high", "pads": {"left": "high", "right": "high"}},
                    {"name": "arc_low", "pads": {"left": "low", "right": "low"}},
                ],
            },
        )


PIVOT = Pivot()


@hookimpl
def vftwin_register_primitives(register) -> None:
    register(PIVOT)

