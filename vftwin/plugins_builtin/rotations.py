"""In-hand rotations about the hand normal, both pads high."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import GraspState, rnd
from vftwin.model.kinematics import FIXED_LEFT, FIXED_RIGHT
from vftwin.planner.problem import Problem
from vftwin.plugins_builtin._common import NO_ARM, command
from vftwin.schemas.plan import StepCommand


@dataclass(frozen=True)
class Rotate:
    name: str
    ccw: bool
    family: str = "rotate"
    reference_cost: float = 3.0
    per_metre: bool = False

    def cost(self, problem: Problem) -> float:
        return problem.step_costs[self.family]

    @property
    def fixed(self) -> str:
        """The pad the roll leaves the object flat on: the position finger's (the left for
        cw, the right for ccw; the twin's roll ends when the new face lies flat on it). The
        plan records the after-state's finger angles of that closed chain."""
        return FIXED_RIGHT if self.ccw else FIXED_LEFT

    def landing(self, problem: Problem, state: GraspState) -> GraspState | None:
        """Where the model's rule puts the object, before the lattice snap: the reference's
        d +- l, or rolling without slip about one corner on each pad (problem.rules,
        GraspSpace.roll_shift)."""
        r = problem.space.rotation(state.grasp, self.ccw)
        if r is None:
            return None
        sh = problem.space.rotation_d_shift(state.grasp, self.ccw, problem.rules.rolling)
        if sh is None:
            return None
        old, new = problem.space.grasps[state.grasp], problem.space.grasps[r.grasp]
        return GraspState(
            r.grasp,
            rnd(state.d_left + sh[0]),
            rnd(state.d_right + sh[1]),
            # the pads keep their height in the hand; z is measured from the new left face
            rnd(state.z + old.t_centre - new.t_centre),
        )

    def successor(self, problem: Problem, state: GraspState) -> GraspState | None:
        raw = self.landing(problem, state)
        if raw is None:
            return None
        nxt = problem.snap(raw, self.name)
        if problem.angles(nxt) is None:
            return None
        return nxt

    def blocked(self, problem: Problem, state: GraspState) -> str | None:
        """Why `successor` returns None here (None when it does not)."""
        if problem.space.rotation(state.grasp, self.ccw) is None:
            return "no neighbouring pair of parallel faces to rotate onto"
        raw = self.landing(problem, state)
        if raw is None:
            return "the rotation has no landing"
        nxt = problem.snap(raw, self.name)
        if problem.angles(nxt) is None:
            w = problem.space.grasps[nxt.grasp].width
            return (f"after it no finger angles within the joint limits hold the object "
                    f"{w * 1e3:.1f} mm wide at d_left = {nxt.d_left * 1e3:.1f} mm, d_right = "
                    f"{nxt.d_right * 1e3:.1f} mm")
        return None

    def command(self, problem: Problem, before: GraspState, after: GraspState) -> StepCommand:
        r = problem.space.rotation(before.grasp, self.ccw)
        alpha = r.angle if r else 0.0
        control = ("torque", "position") if self.ccw else ("position", "torque")
        return command(
            problem,
            after,
            ("high", "high"),
            control,
            NO_ARM,
            fixed=self.fixed,
            rotation={
                "axis": "hand_normal",
                "angle": round((1 if self.ccw else -1) * alpha, 6),
                "angle_deg": round(math.degrees(alpha), 3),
            },
        )


ROTATIONS = (Rotate("rotate_cw", ccw=False), Rotate("rotate_ccw", ccw=True))


@hookimpl
def vftwin_register_primitives(register) -> None:
    for r in ROTATIONS:
        register(r)

