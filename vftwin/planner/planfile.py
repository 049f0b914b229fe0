"""The plan file (schema vftwin-plan/1): what the twin executes and a robot controller reads."""

from __future__ import annotations

from typing import Any

from vftwin.errors import InputError, PluginError
from vftwin.model.grasp import SIDES, GraspState, rnd
from vftwin.planner.problem import Problem
from vftwin.planner.search import SearchResult
from vftwin.plugin_calls import plugin_call, plugin_number, plugin_record
from vftwin.schemas.hand import HandFile
from vftwin.schemas.object import ObjectFile
from vftwin.schemas.plan import PLAN_SCHEMA, PlanFile, PlanStep, Snapshot, StepCommand
from vftwin.schemas.trusted import trusted
from vftwin.schemas.validate import parse


def snapshot(problem: Problem, s: GraspState, fixed: str | None = None) -> Snapshot:
    """The plan's record of state `s`: its finger angles are those of the closed chain with
    the object flat on the `fixed` pad (None, or no such chain: either chain, the left tried
    first), and `flat_on` names the pad of the chain they are (the twin places the object
    by it instead of solving the chains again)."""
    g = problem.space.grasps[s.grasp]
    flat, ang = None, None
    for side in ((fixed,) if fixed in SIDES else ()) + SIDES:  # the left chain tried first
        ang = problem.angles(s, side)
        if ang is not None:
            flat = side
            break
    ov = problem.overlaps(s)
    contact = {}
    for side in SIDES:
        c = problem.space.contact(s.grasp, side, s.d(side), s.z)
        contact[side] = {"face": c.face, "polygon": c.coords(), "area": rnd(c.area)}
    # the model's own values (vftwin.schemas.trusted): no validator is built for them
    return trusted(Snapshot, {
        "state": {**g.describe(), "d_left": s.d_left, "d_right": s.d_right, "z": s.z},
        "finger_angles": {"left": round(ang[0], 6), "right": round(ang[1], 6)} if ang else None,
        "flat_on": flat,
        "contact": contact,
        "overlap": {k: round(v, 6) for k, v in ov.items()},
    })


def _chain(prim: Any) -> str | None:
    """The pad a primitive keeps the object flat on (its `fixed`, e.g. a slide's), or None."""
    fixed = getattr(prim, "fixed", None)
    return fixed if fixed in SIDES else None


def step_snap(problem: Problem, prim: Any, before: GraspState, after: GraspState) -> dict:
    """What the lattice moved each value by in this step (metres): `after` minus the model's
    landing (a primitive's optional `landing(problem, state)`); zero for primitives that keep
    the lattice by construction (slides and moves step by the resolution)."""
    land = getattr(prim, "landing", None)
    raw = land(problem, before) if land is not None else None
    if raw is None or raw.grasp != after.grasp:
        return {"d_left": 0.0, "d_right": 0.0, "z": 0.0}
    return {
        "d_left": rnd(after.d_left - raw.d_left),
        "d_right": rnd(after.d_right - raw.d_right),
        "z": rnd(after.z - raw.z),
    }


def built_in(prim: Any) -> bool:
    """True for the package's own primitives (their class defined in vftwin.plugins_builtin,
    not a third-party subclass): their commands and steps are records of checked values."""
    return type(prim).__module__.startswith("vftwin.plugins_builtin.")


def checked_command(prim: Any, problem: Problem, before: GraspState, after: GraspState
                    ) -> StepCommand:
    """The primitive's command for one step, checked as the twin checks a plan file's step
    (vftwin.schemas.plan.StepCommand: pads high or low, control modes, ...): a plan never
    holds a command that `vftwin simulate` refuses. A third-party primitive may return a
    mapping of the record's fields (`plugin_record`); a built-in's record is its own."""
    what = f"primitive {prim.name!r} command()"
    cmd = plugin_call(what, prim.command, problem, before, after)
    if built_in(prim) and isinstance(cmd, StepCommand):
        return cmd
    return plugin_record(what, cmd, StepCommand, "a command")


def build_plan(
    problem: Problem,
    result: SearchResult,
    *,
    strategy: str,
    heuristic: str,
    weight: float,
) -> PlanFile:
    """The plan file's record of a search result (its JSON: `PlanFile.to_json()`)."""
    by_name = {p.name: p for p in problem.primitives}
    steps: list[PlanStep] = []
    for i, a in enumerate(result.actions):
        before, after = result.states[i], result.states[i + 1]
        prim = by_name[a]
        here = problem.at_state(after)  # an actuated palm: the problem at the step's width
        cmd = checked_command(prim, here, before, after)
        cost = plugin_number(f"primitive {prim.name!r} cost()",
                             plugin_call(f"primitive {prim.name!r} cost()", prim.cost, problem))
        step = {
            "index": i,
            "primitive": a,
            "family": prim.family,
            "cost": round(cost, 9),
            **{k: getattr(cmd, k) for k in StepCommand.model_fields if k in cmd.model_fields_set},
            "snap": step_snap(problem, prim, before, after),
            # the after state's finger angles from the chain the step keeps (a slide: the
            # object flat on its high-friction pad, as its command's angles): with either
            # chain, a slide along the left finger was predicted flat on the right pad at
            # the left chain's angles, 20-27 deg from where the object lies (issue 9)
            "after": snapshot(here, after, _chain(prim)),
        }
        if built_in(prim):
            steps.append(trusted(PlanStep, step))
            continue
        try:  # the rest of the step comes from the primitive too (its family, its landing)
            steps.append(parse(PlanStep, step, None))
        except InputError as e:
            raise PluginError(f"primitive {prim.name!r} makes a plan step the twin refuses: "
                              f"{e}") from None
    final = problem.overlaps(result.final)
    # the object's and the hand's files were validated when read; the steps above were made
    # or checked here; the rest are the search's values
    return trusted(PlanFile, {
        "schema": PLAN_SCHEMA,
        "object": problem.obj.name,
        "task": problem.task.id,
        "hand": problem.hand.name,
        "model": problem.model,
        "strategy": strategy,
        "heuristic": heuristic,
        "weight": weight,
        "resolution": problem.resolution,
        "status": result.status,
        "message": result.message,
        "constraints": [c.name for c in problem.constraints],
        "goals": list(problem.task.goals),
        "object_spec": trusted(ObjectFile, problem.obj.spec),
        "hand_spec": trusted(HandFile, problem.hand.spec),
        "start": snapshot(problem, result.states[0]),
        "steps": steps,
        "totals": {
            "cost": round(float(result.cost), 9),
            "steps": len(steps),
            "overlap": {k: round(v, 6) for k, v in final.items()},
            "goal_reached": problem.is_goal(result.final),
        },
        "stats": {k: (round(v, 6) if isinstance(v, float) else v) for k, v in result.stats.items()},
    })
