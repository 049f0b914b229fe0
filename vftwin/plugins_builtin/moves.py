"""Moving the contact up (gravity) or down (a push against the table), both pads low."""

from __future__ import annotations

from dataclasses import dataclass

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import GraspState
from vftwin.planner.problem import Problem
from vftwin.plugins_builtin._common import command
from vftwin.plugins_builtin.reasons import clearance_reason, mm, pad_height
from vftwin.schemas.plan import StepCommand

EPS = 1e-9


def move_allowed(problem: Problem, s: GraspState) -> bool:
    """MODEL.md §3: clearance - H/2 <= z <= H/2 - h_f/2, with the object on the table."""
    g = problem.space.grasps[s.grasp]
    t = g.t_centre + s.z  # pad centre along the hand normal, object frame
    above_table = t - g.t_min
    return (
        above_table >= problem.hand.move_clearance - EPS
        and t + problem.hand.pad_height / 2 <= g.t_max + EPS
    )


def top_excess(problem: Problem, s: GraspState) -> str:
    """How far the pad's top edge is above the object's top (text)."""
    above, most = pad_height(problem, s)
    return f"its top edge {mm(above - most)} above it"


@dataclass(frozen=True)
class Move:
    name: str
    sign: int  # +1 up: the pads go up the object (z grows)
    family: str = "move"
    reference_cost: float = 10.0  # per step of the reference resolution (5 mm)
    per_metre: bool = True

    def cost(self, problem: Problem) -> float:
        return problem.step_costs[self.family]

    def successor(self, problem: Problem, state: GraspState) -> GraspState | None:
        new = problem.lattice.step(state, "z", self.sign)  # one step along the grid
        if not (move_allowed(problem, state) and move_allowed(problem, new)):
            return None
        return new

    def blocked(self, problem: Problem, state: GraspState) -> str | None:
        """Why `successor` is None here: the clearance above the table, before or after the
        step, or the pad leaving the object's top."""
        if self.successor(problem, state) is not None:
            return None
        need = problem.hand.move_clearance
        if not move_allowed(problem, state):
            if pad_height(problem, state)[0] < need - EPS:
                return clearance_reason(problem, "a move", state, need)
            return f"{self.name}: the pad is past the object's top ({top_excess(problem, state)})"
        new = problem.lattice.step(state, "z", self.sign)
        above = pad_height(problem, new)[0]
        if above < need - EPS:
            return (f"{self.name} would bring the pad centre to {mm(above)} above the table; "
                    f"moves need {mm(need)}")
        return f"{self.name} would put the pad past the object's top ({top_excess(problem, new)})"

    def command(self, problem: Problem, before: GraspState, after: GraspState) -> StepCommand:
        return command(
            problem,
            after,
            ("low", "low"),
            ("position", "position"),
            {
                "motion": "translate",
                "direction": "hand_normal",
                "distance": self.sign * problem.resolution,
                "table_contact": True,
                "mechanism": "gravity" if self.sign > 0 else "prehensile push",
            },
        )


MOVES = (Move("move_up", +1), Move("move_down", -1))


@hookimpl
def vftwin_register_primitives(register) -> None:
    for m in MOVES:
        register(m)

