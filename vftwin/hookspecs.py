"""Every hook vftwin calls. Built-in plugins implement them exactly as third-party ones do.

Each hook receives a `register` callback; the host keeps names, duplicates and sources under
its control (llm's `register_models(register)` pattern). A plugin module implements any
subset of these with `@vftwin.hookimpl`. A plugin's planner half implements the
primitive, constraint, heuristic, strategy and step-cost hooks, its twin half the executor
hook (vftwin/plugins.py, docs/architecture.md "Two-half plugins").
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pluggy

PROJECT = "vftwin"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)

Register = Callable[[Any], None]


@hookspec
def vftwin_register_primitives(register: Register) -> None:
    """Called once when the registry is built. Call `register(primitive)` for each
    manipulation primitive: an object with `name: str`, `family: str`,
    `cost(problem) -> float`, `successor(problem, state) -> GraspState | None` (None when the
    primitive is infeasible from `state`) and `command(problem, before, after) ->
    StepCommand` (`vftwin.schemas.plan`: pads' friction states, control modes, arm motion;
    primitive-specific data under `params`) for the plan file; a mapping of the record's
    fields is accepted too, and validated into one (an invalid one is the plugin's error).
    The primitive states its family's cost itself:
    `reference_cost` (in the reference's units) and `per_metre` (True when the cost scales with
    the resolution, like slides and moves). See `vftwin.plugin_types.Primitive`."""


@hookspec
def vftwin_register_executors(register: Register) -> None:
    """Call `register(executor)` for each primitive the twin can execute: an object with
    `name: str` (the primitive's name, as in the plan's steps) and
    `execute(twin, step) -> None`, where `twin` is the executor API
    (`vftwin.twin.executor.Execution`: pads, finger targets, hand pose targets through the arm;
    finger angles, contacts, the sensed object pose) and `step` the plan step record
    (`vftwin.schemas.plan.PlanStep`: `step.pads.left`, `step.finger_angles.right`, `step.arm`,
    `step.rotation`, `step.slide`, `step.params`, `step.after`).
    An executor never sets the object's pose. See `vftwin.plugin_types.Executor`.
    This is the twin half's hook: the twin builds its registry from the modules that
    implement it (`vftwin.plugins.twin_registry`; an entry point in group `vftwin.twin`, or
    a one-module plugin's `vftwin` module), never from a planner half."""


@hookspec
def vftwin_register_constraints(register: Register) -> None:
    """Call `register(constraint)` for each constraint: `name`, `default_enabled: bool`,
    `uses_last_action: bool`, `check(problem, parent, action, child, parent_action)
    -> str | None` returning the reason a transition is not allowed (None = allowed).
    A constraint with `uses_last_action` may say what a search node must remember of its last
    action: `memory(action)`, or `memory_for(problem)` returning a function of the action and
    the state it led to (default: the action itself, which splits nodes by every last
    action). Optionally `families: frozenset[str]`, the primitive families whose successors
    it can cut: the search then asks it about those only (default: about every primitive).
    See `vftwin.plugin_types.Constraint`."""


@hookspec
def vftwin_register_heuristics(register: Register) -> None:
    """Call `register(heuristic)` for each heuristic: `name`, `admissible: bool`,
    `make(problem) -> Callable[[state, action, parent_action], float]`, built once per planning
    problem. Optionally `unmet_assumptions(primitives, constraints) -> list[str]`: why the
    claimed admissibility does not hold with these primitives and enabled constraints (empty
    when it does). See `vftwin.plugin_types.Heuristic`."""


@hookspec
def vftwin_register_strategies(register: Register) -> None:
    """Call `register(strategy)` for each search strategy: `name`, `description`,
    `priority(g, h, weight) -> float` ordering the one best-first loop (lowest first), and
    `optimal_with_admissible: bool`. See `vftwin.plugin_types.Strategy`."""


@hookspec
def vftwin_register_step_costs(register: Register) -> None:
    """Call `register(step_cost)` for each cost a plan may add to its primitives' costs: an
    object with `name`, `description` and `make(problem, weight) -> Callable[[primitive,
    before, after], float]`, built once per planning problem, returning a finite cost >= 0
    per step (so an admissible heuristic stays admissible). The planner uses one only when
    asked (`vftwin plan --risk L` uses "risk": vftwin/plugins_builtin/risk.py)."""
