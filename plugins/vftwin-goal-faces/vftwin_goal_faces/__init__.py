"""Example vftwin plugin: the `goal-faces` heuristic and the `hold` primitive (with its twin
executor: the twin core knows nothing of `hold`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import vftwin
from vftwin.plugin_types import StepExecutor

hookimpl = vftwin.hookimpl


@dataclass(frozen=True)
class GoalFaces:
    name: str = "goal-faces"
    description: str = "3 when a contacted face holds no goal region, else 0 (admissible)"
    admissible: bool = True

    def make(self, problem: Any):
        sp = problem.space
        faces = {g.face for g in problem.goals}

        def h(state: Any, action: str | None, parent_action: str | None) -> float:
            g = sp.grasps[state.grasp]
            miss = g.left_face not in faces or g.right_face not in faces
            return problem.step_costs["rotate"] if miss else 0.0

        return h

    def unmet_assumptions(self, primitives: Any, constraints: Any) -> list[str]:
        """Admissible while no primitive changes the contacted faces for less than a rotation
        (3): a primitive of a family it does not know, declaring less, breaks that."""
        known = ("slide", "rotate", "move", "pivot", "hold")
        return [f"primitive {p.name!r} (family {p.family!r}) may change faces for less than a "
                f"rotation" for p in primitives
                if p.family not in known and float(getattr(p, "reference_cost", 0.0)) < 3.0]


@dataclass(frozen=True)
class Hold:
    name: str = "hold"
    family: str = "hold"
    reference_cost: float = 0.5
    per_metre: bool = False

    def cost(self, problem: Any) -> float:
        return problem.step_costs[self.family]

    def successor(self, problem: Any, state: Any) -> Any:
        return state

    def command(self, problem: Any, before: Any, after: Any) -> dict[str, Any]:
        a = problem.angles(after) or (0.0, 0.0)
        return {
            "pads": {"left": "high", "right": "high"},
            "control": {"left": "position", "right": "position"},
            "finger_angles": {"left": round(a[0], 6), "right": round(a[1], 6)},
            "arm": {"motion": "none"},
        }


def hold(twin: Any, step: Any) -> None:
    """Both pads high, both fingers held where they are, for 0.3 s (`step`, the plan step
    record, says nothing this executor needs)."""
    twin.set_pads("high", "high")
    here = {s: twin.finger_angle(s) for s in ("left", "right")}
    twin.drive_fingers(here, {"left": "position", "right": "position"}, 0.3)


@hookimpl
def vftwin_register_heuristics(register) -> None:
    register(GoalFaces())


@hookimpl
def vftwin_register_primitives(register) -> None:
    register(Hold())


@hookimpl
def vftwin_register_executors(register) -> None:
    register(StepExecutor("hold", hold, "pads high, fingers held"))
