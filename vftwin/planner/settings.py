"""The planner's settings and their defaults, in one place for the API, the CLI and campaigns.

A weight left open (None) is the heuristic's recommended weight for the search, 1 where none
is recommended; a weight the user gives is used as given. `vftwin plan` and `vftwin validate`
say on stderr when they apply a recommendation.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

# (search, heuristic) -> the weight w of f = g + w h recommended for it
RECOMMENDED_WEIGHTS: dict[tuple[str, str], tuple[float, str]] = {
    ("weighted-astar", "paper"): (100.0, "the authors' f = g + 100 h"),
}
RESOLUTION = 0.005  # m: the default slide/move step (its one home: every default reads it)
CAMPAIGN_TIME_LIMIT = 120.0  # s: the paper's slowest plan took 71 s; past this, the best partial


@dataclass(frozen=True)
class PlannerSettings:
    strategy: str = "astar"
    heuristic: str = "unfold"
    weight: float | None = None  # None: recommended_weight(strategy, heuristic)
    resolution: float = RESOLUTION  # m: slide/move step
    time_limit: float | None = None  # s; past it, the best partial plan
    node_budget: int | None = 2_000_000  # expansions; past it, the best partial plan
    hand: str = "reference"
    disabled_constraints: tuple[str, ...] = ()
    model: str = "physics"  # the planner model, vftwin/data/models/NAME.json (docs/model.md)
    # lambda of the risk cost lambda * -log p_success added per step (vftwin/risk: the hand's
    # success model); 0: the primitives' (paper's) costs only
    risk: float = 0.0

    @property
    def effective_weight(self) -> float:
        return recommended_weight(self.strategy, self.heuristic) if self.weight is None \
            else self.weight

    def recommendation(self) -> str | None:
        """The note to show when the weight is the recommended one (None otherwise)."""
        rec = RECOMMENDED_WEIGHTS.get((self.strategy, self.heuristic))
        if self.weight is not None or rec is None:
            return None
        return (f"note: {self.strategy} + {self.heuristic} plans with --weight {rec[0]:g} "
                f"({rec[1]}); give --weight to choose another")

    def options(self) -> dict[str, Any]:
        """Keyword arguments of `vftwin.planner.api.plan`."""
        return asdict(self)


DEFAULTS = PlannerSettings()


def recommended_weight(strategy: str, heuristic: str) -> float:
    return RECOMMENDED_WEIGHTS.get((strategy, heuristic), (1.0, ""))[0]


def campaign_planner(options: dict[str, Any] | None) -> dict[str, Any]:
    """A campaign's planner settings (as stored in campaign.json): the defaults with a
    planning time limit, then `options`; the weight resolved."""
    opts = dict(options or {})
    strategy = opts.pop("strategy", DEFAULTS.strategy)
    heuristic = opts.pop("heuristic", DEFAULTS.heuristic)
    weight = opts.pop("weight", None)
    return {
        "strategy": strategy,
        "heuristic": heuristic,
        "weight": recommended_weight(strategy, heuristic) if weight is None else weight,
        "resolution": opts.pop("resolution", DEFAULTS.resolution),
        "time_limit": opts.pop("time_limit", CAMPAIGN_TIME_LIMIT),
        **opts,
    }
