"""The risk term lambda * -log p_success in the plan's cost: 0 leaves every paper plan as it
is, > 0 keeps unfold admissible (exact costs-to-go with the term) and never lowers the
plan's predicted success; the plan file and `vftwin plan` show the predicted success."""

from __future__ import annotations

import json
import math

import pytest

from vftwin.model.catalog import Catalog
from vftwin.planner.api import make_problem, plan, solve
from vftwin.planner.exact import exact_costs_to_go
from vftwin.plugins import registry
from vftwin.risk.cost import risk_cost, step_success
from vftwin.risk.model import load_success_model

TASKS = Catalog().task_ids()


def _p_plan(problem, r) -> float:
    p = step_success(problem, load_success_model(problem.hand.name))
    by = {q.name: q for q in problem.primitives}
    return math.prod(p(by[a], b, c) for a, b, c in zip(r.actions, r.states[:-1], r.states[1:],
                                                          strict=True))


@pytest.mark.parametrize("model", ["physics", "reference", "physics-touching"])
def test_lambda_zero_gives_todays_plans_exactly(model):
    """Every paper task under each named planner model (25 x 3: the 75 paper plans): the
    search with the risk term at lambda 0 (the term computed and added on every step) finds
    the same actions, states and cost as without any."""
    for tid in TASKS:
        today = solve(make_problem(tid, model=model))
        p = make_problem(tid, model=model)
        p.step_cost = risk_cost(p, 0.0)
        zero = solve(p)
        assert (zero.status, zero.actions, zero.states) == \
            (today.status, today.actions, today.states), tid
        assert zero.cost == today.cost, tid


@pytest.mark.parametrize("tid", ["hexagonal_prism_short/1", "rectangular_prism_small/4",
                                 "hexagonal_prism_short/2"])
def test_unfold_stays_admissible_with_the_risk_term(tid):
    p = make_problem(tid)
    plain = exact_costs_to_go(p)
    p.step_cost = risk_cost(p, 5.0)
    exact = exact_costs_to_go(p)
    h = registry().get("heuristic", "unfold").make(p)
    finite = 0
    for key, cost in exact.items():
        assert h(key[0], None, None) <= cost + 1e-9, (key, cost)
        assert cost >= plain[key] - 1e-9  # the term only adds
        finite += math.isfinite(cost)
    assert finite > 10
    start = min(c for (s, _m), c in exact.items() if s == p.start)
    assert start > min(c for (s, _m), c in plain.items() if s == p.start)


@pytest.mark.parametrize("tid", ["square_prism/1", "rectangular_prism_curved/1",
                                 "hexagonal_prism_tall/4"])
def test_risk_never_lowers_the_predicted_success(tid):
    """A* + unfold is optimal on cost + lambda (-log P) and the paper's plan on cost alone,
    so the risk-aware plan's P is at least the paper plan's, at a cost at least its cost."""
    p0 = make_problem(tid)
    r0 = solve(p0)
    p1 = make_problem(tid)
    p1.step_cost = risk_cost(p1, 10.0)
    r1 = solve(p1)
    assert r1.status == r0.status == "solved"
    paper1 = sum(p1.step_costs[q.family] for q in p1.primitives for a in r1.actions
                 if q.name == a)
    assert paper1 >= r0.cost - 1e-9
    assert _p_plan(p1, r1) >= _p_plan(p0, r0) - 1e-9


def test_plan_file_and_cli_show_predicted_success(cli, tmp_path):
    from vftwin.twin.plan_check import check_plan

    doc = plan("square_prism/1", risk=3.0).to_json()
    check_plan(doc)
    steps = doc["steps"]
    assert all(0 < s["predicted_success"] < 1 for s in steps)
    tot = doc["totals"]
    assert tot["predicted_success"] == pytest.approx(
        math.prod(s["predicted_success"] for s in steps), rel=1e-4)
    assert tot["risk"] == 3.0
    assert tot["cost"] == pytest.approx(sum(s["cost"] for s in steps))
    assert tot["risk_cost"] == pytest.approx(
        3.0 * sum(-math.log(s["predicted_success"]) for s in steps), rel=1e-4)
    out = tmp_path / "plan.json"
    code, stdout, _ = cli("plan", "square_prism/1", "--risk", "3", "-o", out)
    assert code == 0 and "predicted success: " in stdout and "risk lambda 3" in stdout
    assert json.loads(out.read_text())["totals"]["predicted_success"] == \
        tot["predicted_success"]
    code, _, err = cli("plan", "square_prism/1", "--risk", "-1")
    assert code == 2 and "--risk" in err


def test_risk_needs_the_hands_success_model(cli):
    code, _, err = cli("plan", "square_prism/1", "--risk", "1", "--hand",
                       "reference-uncalibrated")
    assert code != 0 and "no success model for hand 'reference-uncalibrated'" in err
    # without --risk the plan is made, without a prediction
    doc = plan("square_prism/1", hand="reference-uncalibrated").to_json()
    assert "predicted_success" not in doc["totals"]
