"""The re-planning controller's settings: its thresholds and budgets, and the planner's
settings of its re-plans (a `PlannerSettings`, so each planner default has its one home in
vftwin/planner/settings.py). Light: the CLI reads its defaults here at start-up."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from vftwin.errors import InputError
from vftwin.planner.settings import RESOLUTION, PlannerSettings, recommended_weight

# the re-plans' search: the planner's defaults with a node budget per attempt (a plan in the
# loop is fast or none: 30 000 expansions take 4-8 s). The budgets that decide count
# expansions, so a re-plan ends the same way on a loaded machine as on an idle one (with a
# 5 s time limit, a 5.5 s correction of rectangular_prism_curved/2 came back as another plan
# under load and the campaign dropped one more trial: docs/risk.md); the time limits are a
# safety net for a stalled plugin only
REPLANNING = PlannerSettings(time_limit=60.0, node_budget=30_000)
# the record's planner keys (trial results, summaries): their names before the planner
# settings moved inside, so old records read the same
_PLANNER_KEYS = {
    "strategy": "strategy",
    "heuristic": "heuristic",
    "weight": "weight",
    "time_limit_s": "time_limit",
    "node_budget": "node_budget",
    "risk": "risk",
}


def resolutions_for(res: float) -> tuple[float, ...]:
    """The plan's resolution first, then finer ones (a correction smaller than a step)."""
    out = [res]
    for r in (res / 2, 0.001):
        if r < out[-1] - 1e-12:
            out.append(r)
    return tuple(out)


@dataclass(frozen=True)
class ControlSettings:
    """Thresholds, budget and the planner's settings for re-planning (SI units)."""

    # re-plan when d_left, d_right or z is off the plan by more: half a 5 mm step, i.e. when
    # the measured state is nearer another grid point than the predicted one (the twin's
    # primitives land 1-2 mm off as a rule; a tighter threshold re-plans after every step
    # and the fine plans it makes spend the budget without converging)
    position_m: float = RESOLUTION / 2
    angle_rad: float = math.radians(2.0)  # ... or the distal direction by more
    # once the plan is spent outside the goals: the re-plan's lattice snaps at most this
    final_position_m: float = 0.0005
    goal_overlap: float = 0.99  # stop when both measured footprints are this much inside
    max_steps: int = 60  # primitives executed at most
    resolutions: tuple[float, ...] = resolutions_for(RESOLUTION)  # tried in turn
    planner: PlannerSettings = field(default=REPLANNING)  # each re-plan's search
    # total re-planning of one run (a trial), in search expansions: once spent, the current
    # plan is followed to its end without re-planning (measured before the budget: median
    # 0.17 s per trial, worst 51.3 s: rectangular_prism_curved/1, 31 re-plans in one trial;
    # 120 000 expansions take 15-35 s)
    # (None: no such budget, as in records written before it existed)
    planning_budget_nodes: int | None = 120_000
    # ... and in seconds, a safety net only (the expansions decide: see REPLANNING)
    planning_budget_s: float = 120.0
    # planner model of re-plans; None: the plan file's, else the planner settings' (physics)
    model: str | None = None
    # a re-plan's runs of slides grouped by finger, the finger just slid along first: the same
    # cost with fewer chain switches (vftwin/planner/grouping.py)
    group_slides: bool = True
    # when no plan exists from a measured distal that none of the planner's grasps has (the
    # object turned in the face plane, e.g. a roll that did not finish), re-plan from the
    # face's own direction nearest it (an edge's, or across one) within this angle; 0: never
    # (hexagonal_prism_short/1 under default noise: 11.6 deg off, no plan from there)
    face_snap_rad: float = math.radians(20.0)
    # stop when the predicted success of the plan's remaining steps (the hand's success
    # model, vftwin/risk: the chance they hold the object) is below what the trial already
    # holds, the smaller measured goal overlap: ending now keeps that for sure, going on
    # gains at most 1 - overlap and risks the whole trial (docs/risk.md, "Closed loop")
    value_stop: bool = True
    # off the plan by more than the thresholds but the rest of the plan, shifted by the
    # residual, still ends in the goals within the hand's range, without a rotation or a
    # pivot on the way: keep the plan (a re-plan adds steps, each a chance to drop)
    keep_harmless: bool = True
    # a re-plan mid-plan (the faces the predicted ones, steps left) whose predicted success is
    # below the current plan's remaining steps' is refused: the plan is kept (re-plans from
    # a state a slide left off put the next slides' contacts at a fingertip, docs/risk.md)
    refuse_riskier: bool = True
    # mid-plan, the measured faces the predicted ones: follow the plan whatever the residual
    # (its steps are what open loop executes) and correct the residual once the plan is
    # spent; re-plan mid-plan only when the faces are not the predicted ones. Re-plans from
    # where a slide left the object 2-5 mm off dropped more than the plan they replaced
    # (docs/risk.md, "Closed loop"); False: re-plan on every residual over the thresholds
    follow_plan: bool = True
    # once the plan given is spent outside the goals (the correction), stop when this many
    # steps did not raise the smaller measured goal overlap (by > 0.005); 0: never
    correction_stall: int = 5
    # in the correction, a next step that slides a finger already in its goal (its measured
    # overlap >= goal_overlap) stops the trial: a slide moves only its own finger's contact,
    # so it cannot raise the held overlap, and like every step it can drop the object (a
    # correction plan planned for 1 mm slides keeps its later slides after a first one that
    # went further; rectangular_prism_curved/3, seed 1: docs/risk.md, "Closed loop")
    stop_in_goal_slides: bool = True
    # in the correction, a next slide whose pad engagement (the success model's feature: the
    # smaller pad contact area over the pad height squared, before or after it) is below this
    # stops the trial: the other pad holds the object through that patch while this one
    # slides; the campaigns' slides below 0.25 failed 4 times in 175 (2.3 %) against 30 in
    # 11264 (0.27 %), the success model predicts 1.2 % (docs/risk.md, "Closed loop"); 0: never
    correction_min_engagement: float = 0.25

    def __post_init__(self) -> None:
        if self.position_m <= 0 or self.angle_rad <= 0 or self.final_position_m <= 0:
            raise InputError("the re-planning thresholds must be > 0")
        if (self.planner.time_limit or 0) <= 0 or self.planning_budget_s < 0:
            raise InputError("the re-planning time limit must be > 0 and its budget >= 0")
        if self.planning_budget_nodes is not None and self.planning_budget_nodes < 0:
            raise InputError(
                f"the re-planning budget must be >= 0 expansions, got {self.planning_budget_nodes}"
            )
        if not 0 < self.goal_overlap <= 1:
            raise InputError(f"goal overlap must be in (0, 1], got {self.goal_overlap}")
        if not 0 <= self.face_snap_rad <= math.pi / 4:
            raise InputError("the face snap angle must be in [0, 45] deg")
        if self.correction_stall < 0:
            raise InputError(f"the correction stall must be >= 0, got {self.correction_stall}")
        if not 0 <= self.correction_min_engagement <= 1:
            raise InputError(
                "the correction's minimum pad engagement must be in [0, 1], got "
                f"{self.correction_min_engagement}"
            )
        if self.max_steps < 0:
            raise InputError(f"the step budget must be >= 0, got {self.max_steps}")
        if not self.resolutions or any(not 0 < r <= 0.05 for r in self.resolutions):
            raise InputError("re-planning resolutions must be in (0, 0.05] m")

    @property
    def time_limit_s(self) -> float:
        """Each re-plan attempt's time limit (s)."""
        return float(self.planner.time_limit or 0.0)

    def record(self) -> dict[str, Any]:
        """The settings as trial results and summaries record them: flat, the planner's
        under the names they had before they moved inside (`from_record` reads both)."""
        p, d = self.planner, dataclasses.asdict(self)
        del d["planner"]
        d["resolutions"] = list(self.resolutions)
        planner = {k: getattr(p, name) for k, name in _PLANNER_KEYS.items()}
        planner["weight"] = p.effective_weight
        order = (
            "position_m",
            "angle_rad",
            "final_position_m",
            "goal_overlap",
            "max_steps",
            "resolutions",
            "strategy",
            "heuristic",
            "weight",
            "time_limit_s",
            "planning_budget_s",
            "planning_budget_nodes",
            "node_budget",
            "model",
            "group_slides",
            "face_snap_rad",
            "risk",
            "value_stop",
            "keep_harmless",
            "refuse_riskier",
            "follow_plan",
            "correction_stall",
            "stop_in_goal_slides",
            "correction_min_engagement",
        )
        both = {**d, **planner}
        return {k: both[k] for k in order}

    @classmethod
    def from_record(cls, rec: dict[str, Any]) -> ControlSettings:
        """The settings of a `record()` (or of a record written before the planner settings
        moved inside: the same keys)."""
        own = {f.name for f in dataclasses.fields(cls)} - {"planner"}
        kw = {k: v for k, v in rec.items() if k in own}
        if "planning_budget_nodes" not in rec and "planning_budget_s" in rec:
            kw["planning_budget_nodes"] = None  # recorded before re-plans counted expansions
        if "resolutions" in kw:
            kw["resolutions"] = tuple(kw["resolutions"])
        planner = dataclasses.replace(
            REPLANNING, **{name: rec[k] for k, name in _PLANNER_KEYS.items() if k in rec}
        )
        if planner.weight == recommended_weight(planner.strategy, planner.heuristic):
            planner = dataclasses.replace(planner, weight=None)  # recorded as resolved
        return cls(**kw, planner=planner)
