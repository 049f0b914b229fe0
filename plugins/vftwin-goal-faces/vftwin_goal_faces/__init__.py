"""Example vftwin plugin: the `goal-faces` heuristic and the `hold` primitive."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pluggy

hookimpl = pluggy.HookimplMarker("vftwin")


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


@dataclass(frozen=True)
class Hold:
    name: str = "hold"
    family: str = "hold"

    def cost(self, problem: Any) -> float:
        return 0.5

    def successor(self, problem: Any, state: Any) -> Any:
        return state

    def command(self, problem: Any, before: Any, after: Any) -> dict[str, Any]:
        return {
            "pads": {"left": "high", "right": "high"},
            "control": {"left": "position", "right": "position"},
            "finger_angles": {},
            "arm": {"motion": "none"},
        }


@hookimpl
def vftwin_register_heuristics(register) -> None:
    register(GoalFaces())


@hookimpl
def vftwin_register_primitives(register) -> None:
    register(Hold())
