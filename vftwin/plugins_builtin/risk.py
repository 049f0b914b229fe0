"""The risk step cost: `lambda * (-log p_success)` per step from the hand's success model
(vftwin/risk, vftwin/data/success/), used by `vftwin plan --risk L`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from vftwin.hookspecs import hookimpl


@dataclass(frozen=True)
class RiskCost:
    name: str = "risk"
    description: str = ("lambda * -log p_success of each step, p from the hand's success "
                        "model fitted on feasibility-atlas samples (>= 0: admissible "
                        "heuristics stay admissible)")

    def make(self, problem: Any, weight: float) -> Any:
        from vftwin.risk.cost import risk_cost

        return risk_cost(problem, weight)


@hookimpl
def vftwin_register_step_costs(register: Any) -> None:
    register(RiskCost())
