"""Slides: the object slides along one finger (its pad low) while it sticks to the other."""

from __future__ import annotations

from dataclasses import dataclass

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import GraspState
from vftwin.model.kinematics import FIXED_LEFT, FIXED_RIGHT
from vftwin.planner.problem import Problem
from vftwin.plugins_builtin._common import NO_ARM, command
from vftwin.plugins_builtin.reasons import joint_limit_reason, mm
from vftwin.schemas.plan import StepCommand


@dataclass(frozen=True)
class Slide:
    name: str
    side: str  # the finger the object slides along (its pad is low)
    sign: int  # +1 up (toward the fingertip: d grows), -1 down
    family: str = "slide"
    reference_cost: float = 1.0  # per step of the reference resolution (5 mm)
    per_metre: bool = True

    @property
    def fixed(self) -> str:
        # the object stays fixed to the other, high-friction finger
        return FIXED_RIGHT if self.side == "left" else FIXED_LEFT

    def cost(self, problem: Problem) -> float:
        return problem.step_costs[self.family]

    def successor(self, problem: Problem, state: GraspState) -> GraspState | None:
        # one resolution step along the grid (one float value per grid point)
        new = problem.lattice.step(state, f"d_{self.side}", self.sign)
        if problem.angles(new, self.fixed) is None:
            return None
        return new

    def blocked(self, problem: Problem, state: GraspState) -> str | None:
        """Why `successor` is None here (the joint limits of the chain the slide keeps)."""
        if self.successor(problem, state) is not None:
            return None
        new = problem.lattice.step(state, f"d_{self.side}", self.sign)
        return f"{self.name} to d_{self.side} = {mm(new.d(self.side))}: " + joint_limit_reason(
            problem, new, self.fixed)

    def command(self, problem: Problem, before: GraspState, after: GraspState) -> StepCommand:
        pads = ("low", "high") if self.side == "left" else ("high", "low")
        # MODEL.md §3: which finger is position-controlled for each slide
        position = {
            ("left", -1): "left",
            ("left", 1): "right",
            ("right", -1): "right",
            ("right", 1): "left",
        }[(self.side, self.sign)]
        control = ("position", "torque") if position == "left" else ("torque", "position")
        return command(
            problem,
            after,
            pads,
            control,
            NO_ARM,
            self.fixed,
            slide={"finger": self.side, "distance": self.sign * problem.resolution},
        )


SLIDES = (
    Slide("slide_left_up", "left", +1),
    Slide("slide_left_down", "left", -1),
    Slide("slide_right_up", "right", +1),
    Slide("slide_right_down", "right", -1),
)


@hookimpl
def vftwin_register_primitives(register) -> None:
    for s in SLIDES:
        register(s)

