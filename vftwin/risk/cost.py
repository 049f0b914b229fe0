"""The risk term of a plan's cost, `lambda * (-log p_success)` per step, and the predicted
success of a plan's steps.

-log p >= 0 for every p <= 1, so the term only adds to a step's cost: a heuristic that is a
lower bound of the primitives' costs stays one of the total (unfold stays admissible).
p is clipped to [P_MIN, 1 - P_MIN] (vftwin/risk/model.py), so the term is finite.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from vftwin.errors import InputError
from vftwin.model.grasp import GraspState
from vftwin.planner.problem import Problem
from vftwin.risk.features import step_features
from vftwin.risk.model import SuccessModel, find_success_model, load_success_model
from vftwin.schemas.plan import PlanFile, Snapshot, Totals

StepCost = Callable[[Any, GraspState, GraspState], float]


def step_success(problem: Problem, model: SuccessModel) -> StepCost:
    """p_success(primitive, before, after) of one problem, remembered per step."""
    memo: dict[tuple[str, GraspState, GraspState], float] = {}

    def p(prim: Any, before: GraspState, after: GraspState) -> float:
        k = (prim.name, before, after)
        v = memo.get(k)
        if v is None:
            v = memo[k] = model.p_success(prim.family, step_features(problem, before, after))
        return v

    return p


def risk_cost(problem: Problem, weight: float) -> StepCost:
    """The step cost `weight * -log p_success` (weight = lambda >= 0) of the problem's hand's
    success model; NotFoundError when the hand has none."""
    if not (math.isfinite(weight) and weight >= 0):
        raise InputError(f"--risk must be a finite number >= 0, got {weight}")
    p = step_success(problem, load_success_model(problem.hand.name))

    def cost(prim: Any, before: GraspState, after: GraspState) -> float:
        return weight * -math.log(p(prim, before, after))

    return cost


def annotate(problem: Problem, plan: PlanFile, weight: float) -> PlanFile:
    """The plan with each step's predicted success and the plan's (their product), and
    `risk` (lambda) in its totals; unchanged when the hand has no success model.
    With weight > 0 the totals' cost stays the primitives' costs and `risk_cost` is the sum
    of the risk terms."""
    model = find_success_model(problem.hand.name)
    if model is None or not plan.steps:
        return plan
    p = step_success(problem, model)
    by_name = {q.name: q for q in problem.primitives}
    states = plan_states(problem, plan)
    total, minus_log = 1.0, 0.0
    steps = []
    for step, (before, after) in zip(plan.steps, states, strict=True):
        ps = p(by_name[step.primitive], before, after)
        steps.append(step.model_copy(update={"predicted_success": round(ps, 6)}))
        total *= ps
        minus_log += -math.log(ps)
    tot: dict[str, Any] = {"predicted_success": round(total, 6), "risk": weight}
    if weight > 0:  # the search's g held both; the plan's cost stays the primitives'
        tot["cost"] = round(sum(float(s.cost or 0.0) for s in plan.steps), 9)
        tot["risk_cost"] = round(weight * minus_log, 9)
    totals = plan.totals or Totals()
    return plan.model_copy(update={"steps": steps, "totals": totals.model_copy(update=tot)})


def reannotate(problem: Problem, doc: dict[str, Any]) -> dict[str, Any]:
    """A plan document (a plan file's JSON) with each step's `predicted_success` and the
    plan's (`totals.predicted_success`) recomputed by the success model installed now, so
    that one model decides (a plan file keeps the values of the model it was planned with);
    unchanged when the hand has none. A step of a primitive the problem does not have keeps
    its value."""
    import numpy as np

    model = find_success_model(problem.hand.name)
    if model is None or not doc.get("steps"):
        return doc
    p = step_success(problem, model)
    by_name = {q.name: q for q in problem.primitives}

    def state(snap: dict[str, Any]) -> GraspState:
        st = snap["state"]
        gid = problem.space.grasp_id(str(st["left_face"]), np.asarray(st["distal"], dtype=float))
        return GraspState(gid, float(st["d_left"]), float(st["d_right"]), float(st["z"]))

    ss = [state(s) for s in [doc["start"], *(s["after"] for s in doc["steps"])]]
    steps, total = [], 1.0
    for step, before, after in zip(doc["steps"], ss[:-1], ss[1:], strict=True):
        prim = by_name.get(str(step.get("primitive")))
        if prim is not None:
            step = {**step, "predicted_success": round(p(prim, before, after), 6)}
        steps.append(step)
        total *= float(step.get("predicted_success") or 1.0)
    totals = {**(doc.get("totals") or {}), "predicted_success": round(total, 6)}
    return {**doc, "steps": steps, "totals": totals}


def reannotate_plan(doc: dict[str, Any]) -> dict[str, Any]:
    """`reannotate` of a plan document on its own task (its object, hand, start, goals,
    resolution and planner model): what a reader without the catalog's task uses, such as
    a campaign's report reading old plan files. Unchanged when the hand has no success model
    or the document has no steps or lacks what its problem is built from."""
    from vftwin.model.hand import hand_from_spec
    from vftwin.model.objects import StartGrasp, Task, object_from_spec
    from vftwin.model.rules import DEFAULT_MODEL
    from vftwin.planner.problem import build_problem
    from vftwin.planner.settings import RESOLUTION

    spec, hand_spec, start = doc.get("object_spec"), doc.get("hand_spec"), doc.get("start")
    if not doc.get("steps") or not all(isinstance(x, dict) for x in (spec, hand_spec, start)):
        return doc
    where = str(doc.get("task") or "plan")
    hand = hand_from_spec(hand_spec, f"{where} hand_spec")
    if find_success_model(hand.name) is None:  # before the problem: nothing to recompute
        return doc
    obj = object_from_spec(spec, where=f"{where} object_spec")
    st = start["state"]
    grasp = StartGrasp(
        str(st["left_face"]),
        str(st["right_face"]),
        tuple(float(x) for x in st["distal"]),  # type: ignore[arg-type]
        float(st["d_left"]),
        float(st["d_right"]),
        float(st["z"]),
    )
    name = where.split("/", 1)[-1]
    task = Task(obj.name, name, grasp, tuple(str(g) for g in doc.get("goals") or ()))
    problem = build_problem(
        obj,
        task,
        hand,
        resolution=float(doc.get("resolution") or RESOLUTION),
        model=str(doc.get("model") or DEFAULT_MODEL),
    )
    return reannotate(problem, doc)


def plan_states(problem: Problem, plan: PlanFile) -> list[tuple[GraspState, GraspState]]:
    """(before, after) grasp states of each step, from the plan's snapshots."""
    import numpy as np

    def state(snap: Snapshot) -> GraspState:
        st = snap.state
        gid = problem.space.grasp_id(st.left_face, np.asarray(st.distal, dtype=float))
        return GraspState(gid, float(st.d_left), float(st.d_right), float(st.z))

    ss = [state(s) for s in [plan.start, *(s.after for s in plan.steps)]]
    return list(zip(ss[:-1], ss[1:], strict=True))
