"""A planning problem: object, hand, start grasp state, goal regions, costs and constraints."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from vftwin.errors import InfeasibleError, InputError, PluginError
from vftwin.model.grasp import LEFT, RIGHT, SIDES, GraspState, memo, with_palm
from vftwin.model.hand import Hand
from vftwin.model.kinematics import FIXED_LEFT, FIXED_RIGHT
from vftwin.model.lattice import Lattice
from vftwin.model.objects import ObjectModel, Region, Task
from vftwin.model.rules import (
    DEFAULT_MODEL,
    REFERENCE_MODEL,
    REFERENCE_RULES,
    ModelRules,
    load_model,
)
from vftwin.model.start_checks import pad_height_reason
from vftwin.model.tables import MISSING, Table
from vftwin.planner.settings import RESOLUTION
from vftwin.plugin_types import Constraint, Primitive
from vftwin.plugins import Registry, registry

load_model(DEFAULT_MODEL)  # the default model read at start-up (as the imports), not per task

REFERENCE_RESOLUTION = 0.005  # m: the reference unit (a slide step of 5 mm costs 1)
# each primitive states its family's cost (`reference_cost`, `per_metre`); `costs` overrides
GOAL_TOL = 1e-3  # relative: area(contact ∩ goal) >= (1 - tol) area(contact); the paper's
# catalog rounds hexagon vertices to 1e-6 m, so a strict test would miss exact fits


@dataclass
class Problem:
    obj: ObjectModel
    hand: Hand
    task: Task
    resolution: float = RESOLUTION
    costs: dict[str, float] = field(default_factory=dict)  # family -> override of its cost
    min_contact_area: float = 1.0e-4  # m^2, a constraint's parameter
    goal_tol: float = GOAL_TOL
    objective_weight: float = 0.01  # w of the paper's objective E + w sum g (E in cm^2)
    primitives: list[Primitive] = field(default_factory=list)
    constraints: list[Constraint] = field(default_factory=list)
    # the planner model (vftwin/data/models/): its name and the rules primitives follow
    model: str = REFERENCE_MODEL
    rules: ModelRules = REFERENCE_RULES
    # the pad the object lies flat on at the start when something before the plan says so
    # (a re-plan: the step just executed); None: the start's rule (the left chain first)
    start_chain: str | None = None
    # a start measured on the hand (a closed-loop re-plan): where the object is, so not held
    # to the pad-height rule of a start a person states (vftwin/model/start_checks.py)
    start_measured: bool = False
    # what planning reuses (vftwin/planner/reuse.py: PlanningContext); None: the process's
    context: Any = field(default=None, repr=False, compare=False)
    # a cost the search adds to each step's primitive cost, f(primitive, before, after) >= 0
    # (a step-cost plugin's, e.g. the risk term: vftwin/risk); None: the primitives' costs only
    step_cost: Any = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (0 < self.resolution <= 0.05):
            raise InputError(f"resolution {self.resolution} m must be in (0, 0.05]")
        from vftwin.planner import reuse

        ctx = self.context = reuse.context(self.context)
        self.space, space_reused = ctx.grasp_space(self.obj, self.hand)
        self.reused: list[str] = [space_reused] if space_reused else []
        # cost of one step of each family, in the reference's units: slides and moves are
        # priced per distance (MODEL.md §4: a slide step costs its resolution)
        self.step_costs = family_costs(self.primitives, self.resolution, self.costs)
        self.goals: list[Region] = [self.obj.regions[g] for g in self.task.goals]
        self.start = self.space.start_state(self.task.start)
        # an actuated palm: the width is part of the state (a fixed palm's states are not
        # touched), the start at the hand file's palm_width; `at(width)` is the problem at
        # another width (its hand and grasp space), shared by every view
        self._views: dict[float, Problem] = {}
        if self.hand.actuated:
            self.start = with_palm(self.start, self.hand.palm_width)
        # the state lattice (vftwin/model/lattice.py): primitives landing on a new grasp snap
        self.lattice = Lattice(self.space, self.resolution, self.start, self.rules.rolling)
        # actions after which no primitive may follow (their landings are never snapped)
        self.terminal_actions = frozenset(
            a for c in self.constraints for a in getattr(c, "ends_plan", ())
        )
        # the goal tables are keyed by grasp id: they belong to this grasp space (a space
        # rebuilt after the cache evicted it numbers its grasps in another order; tables of
        # the old one gave wrong overlaps, and plans without their rotation or with no step)
        key = (ctx.object_key(self.obj), ctx.hand_key(self.hand), reuse.goals_key(self.goals),
               self.space.token)
        tables, tables_reused = ctx.task_tables(key)
        if "overlap" not in tables:  # new, or loaded from the disk cache (plain data only)
            tables["overlap"] = memo(tables["overlap_data"], self._overlap)
        self.overlap = tables["overlap"]
        self._goal_boxes: Table = tables["goal_boxes"]  # (grasp, side) -> boxes or None
        if tables_reused:
            self.reused.append(tables_reused)
        self._tables_key = key

    @property
    def reuse_key(self) -> tuple:
        """Everything a heuristic's tables may depend on (vftwin/planner/reuse.py)."""
        return (
            *self._tables_key,
            self.lattice.key(),
            tuple(sorted(self.step_costs.items())),
            tuple(sorted(c.name for c in self.constraints)),
            self.rules.key(),
            self.min_contact_area,
            self.goal_tol,
            self.hand.d_min,
        )

    def at(self, width: float) -> Problem:
        """This problem with the palm at `width` (m): the same task, lattice and goal tables,
        the hand and grasp space at that width (an actuated palm; docs/model.md)."""
        if width == self.hand.palm_width:
            return self
        v = self._views.get(width)
        if v is None:
            v = copy.copy(self)
            v.hand = self.hand.with_palm(width)
            v.space = self.space.at_palm(width)
            self._views[width] = v
        return v

    def at_state(self, s: GraspState) -> Problem:
        """The problem at `s`'s palm width (itself for a fixed palm's states)."""
        return self if s.__class__ is GraspState else self.at(s.palm)  # type: ignore[attr-defined]

    def snap(self, s: GraspState, action: str) -> GraspState:
        """`s` on the lattice, unless `action` ends every plan (nothing is expanded after it)."""
        return s if action in self.terminal_actions else self.lattice.snap(s)[0]

    # -- goal regions ---------------------------------------------------------------------
    def goals_on(self, face: str) -> list[Region]:
        return [g for g in self.goals if g.face == face]

    def goal_boxes(self, grasp: int, side: str) -> list[tuple[float, float, float, float]] | None:
        """The goals on this finger's face as (s, t) boxes, or None if any is not a box."""
        k = (grasp, side)
        got = self._goal_boxes[k]
        if got is MISSING:
            g = self.space.grasps[grasp]
            boxes = [
                self.space.st_box_of(grasp, self.obj.region_3d(r))
                for r in self.goals_on(g.face(side))
            ]
            got = self._goal_boxes.put(k, None if any(b is None for b in boxes) else boxes)
        return got

    def _overlap(self, grasp: int, side: str, d: float, z: float) -> float:
        """area(contact ∩ best goal) / area(contact) for one finger."""
        c = self.space.contact(grasp, side, d, z)
        if c.area <= 0:
            return 0.0
        best = 0.0
        if c.st_box is not None:
            boxes = self.goal_boxes(grasp, side)
            if boxes is not None:
                a = c.st_box
                for b in boxes:
                    w = min(a[2], b[2]) - max(a[0], b[0])
                    h = min(a[3], b[3]) - max(a[1], b[1])
                    if w > 0 and h > 0:
                        best = max(best, w * h / c.area)
                return best
        for g in self.goals_on(c.face):
            best = max(best, c.polygon.intersection(g.polygon).area / c.area)
        return best

    def overlaps(self, s: GraspState) -> dict[str, float]:
        return {
            LEFT: self.overlap(s.grasp, LEFT, s.d_left, s.z),
            RIGHT: self.overlap(s.grasp, RIGHT, s.d_right, s.z),
        }

    def is_goal(self, s: GraspState) -> bool:
        lim = 1.0 - self.goal_tol
        return (
            self.overlap(s.grasp, LEFT, s.d_left, s.z) >= lim
            and self.overlap(s.grasp, RIGHT, s.d_right, s.z) >= lim
        )

    def outside_area(self, s: GraspState) -> float:
        """E(s): contact area left outside the goal regions, both fingers (m^2)."""
        out = 0.0
        for side in SIDES:
            c = self.space.contact(s.grasp, side, s.d(side), s.z)
            out += c.area * (1.0 - self.overlap(s.grasp, side, s.d(side), s.z))
        return out

    def objective(self, s: GraspState, g: float) -> float:
        return self.outside_area(s) * 1e4 + self.objective_weight * g

    # -- kinematics -----------------------------------------------------------------------
    def angles(self, s: GraspState, fixed: str | None = None) -> tuple[float, float] | None:
        sp = self.space if s.__class__ is GraspState else self.at_state(s).space
        return sp.angles(s.grasp, s.d_left, s.d_right, fixed, self.rules.closed_chain)

    def check_start(self, where: str | None = None) -> None:
        where = where or self.task.id
        s = self.start
        h = self.hand
        for side in SIDES:
            d = s.d(side)
            if not h.d_in_range(d):
                raise InfeasibleError(
                    f"start grasp: d_{side} = {d:.4f} m is outside the hand's range "
                    f"[{h.d_min}, {h.d_max}] m",
                    where,
                )
            c = self.space.contact(s.grasp, side, d, s.z)
            if c.area <= 0:
                raise InfeasibleError(
                    f"start grasp: the {side} pad does not touch face {c.face} (z = {s.z} m)",
                    where,
                )
        if not self.start_measured:
            why = pad_height_reason(self.space, s.grasp, s.z)
            if why is not None:
                raise InfeasibleError(f"start grasp: {why}", where)
        if self.angles(s) is None:
            w = self.space.grasps[s.grasp].width
            raise InfeasibleError(
                f"start grasp: no finger angles within the joint limits hold an object "
                f"{w:.4g} m wide at d_left = {s.d_left} m, d_right = {s.d_right} m "
                f"(theta_left <= {h.theta_left_max} rad, theta_right >= {h.theta_right_min} rad; "
                "docs/model.md section 5)",
                where,
            )


FIXED_FOR = {"left": FIXED_LEFT, "right": FIXED_RIGHT}


def family_costs(primitives: Sequence[Primitive], resolution: float,
                 overrides: dict[str, float] | None = None) -> dict[str, float]:
    """Cost of one step of each family, as its primitives declare it (`reference_cost`, in
    the reference's units, scaled by the resolution when `per_metre`: MODEL.md §4, a slide
    step costs its resolution); `overrides` replaces a family's reference cost."""
    scale = resolution / REFERENCE_RESOLUTION
    out: dict[str, float] = {}
    for p in primitives:
        ref = getattr(p, "reference_cost", None)
        if ref is None or p.family in out:
            continue
        ref = float((overrides or {}).get(p.family, ref))
        out[p.family] = ref * scale if getattr(p, "per_metre", False) else ref
    return out


def build_problem(
    obj: ObjectModel,
    task: Task,
    hand: Hand,
    *,
    resolution: float = RESOLUTION,
    disabled_constraints: Sequence[str] = (),
    enabled_constraints: Sequence[str] = (),
    reg: Registry | None = None,
    min_contact_area: float | None = None,
    model: str = DEFAULT_MODEL,
    context: Any = None,
) -> Problem:
    """The problem of a task under the named planner model (vftwin/data/models/): its rules,
    and its constraints less those it or the caller switch off (unknown names fail here)."""
    reg = reg or registry()
    pm = load_model(model)
    for n in list(disabled_constraints) + list(enabled_constraints):
        reg.get("constraint", n)  # unknown names fail here, clearly
    known = {c.name for c in reg.all("constraint")}
    off = (set(disabled_constraints) | (set(pm.disabled_constraints) & known)) - set(
        enabled_constraints)
    # primitives and constraints of an actuated palm (`needs_actuated_palm`) join only the
    # problems of such hands: a fixed palm's search, plans and stats are as they were
    def fits(x: Any) -> bool:
        return hand.actuated or not getattr(x, "needs_actuated_palm", False)

    cons = [
        c
        for c in reg.all("constraint")
        if (c.default_enabled or c.name in enabled_constraints) and c.name not in off and fits(c)
    ]
    p = Problem(
        obj=obj,
        hand=hand,
        task=task,
        resolution=resolution,
        primitives=[x for x in reg.all("primitive") if fits(x)],
        constraints=cons,
        model=pm.name,
        rules=pm.rules,
        context=context,
    )
    if min_contact_area is not None:
        p.min_contact_area = min_contact_area
    for prim in p.primitives:
        if prim.family not in p.step_costs:
            try:
                prim.cost(p)
            except KeyError:
                raise PluginError(
                    f"primitive {prim.name!r} ({reg.source('primitive', prim.name)}) states no "
                    f"cost for its family {prim.family!r}: give it reference_cost and per_metre"
                ) from None
    return p
