"""The actuated palm in the planner (issue 33): the width in the state only for an actuated
hand, palm steps as a plugin, the unfold bound admissible with them, reasons naming the palm."""

from __future__ import annotations

import pytest

from vftwin.model.grasp import GraspState, PalmState
from vftwin.planner.api import make_problem, solve
from vftwin.plugins import registry
from vftwin.plugins_builtin.constraint_base import Step
from vftwin.plugins_builtin.palm import PALM_STEPS, PalmPath

from .test_admissible import _checked_unfold

PALM_HAND = "reference_actuated_palm"


def test_a_fixed_palm_problem_knows_no_palm() -> None:
    p = make_problem("square_prism/1")
    assert p.start.__class__ is GraspState
    assert not any(x.family == "palm" for x in p.primitives)
    assert "palm_path" not in {c.name for c in p.constraints}
    assert p.at_state(p.start) is p


def test_an_actuated_palm_problem_has_the_width_in_its_state() -> None:
    p = make_problem("square_prism/1", hand=PALM_HAND)
    assert isinstance(p.start, PalmState) and p.start.palm == 0.06
    names = {x.name for x in p.primitives}
    assert {"palm_widen", "palm_narrow"} <= names
    assert "palm_path" in {c.name for c in p.constraints}
    widen = next(x for x in p.primitives if x.name == "palm_widen")
    s = widen.successor(p.at_state(p.start), p.start)
    assert isinstance(s, PalmState) and s.palm == pytest.approx(0.07)
    assert (s.grasp, s.d_left, s.d_right, s.z) == (
        p.start.grasp,
        p.start.d_left,
        p.start.d_right,
        p.start.z,
    )
    # the kinematics take the current width: the fingers open wider at the wider palm
    a0, a1 = p.angles(p.start), p.angles(s)
    assert a0 is not None and a1 is not None and a1 != a0
    assert p.at(0.07).hand.palm_width == 0.07 and p.at(0.07).space.hand.palm_width == 0.07
    # the other primitives keep the width (the search puts it back on their successors)
    r = solve(p, node_budget=2000)
    assert r.status == "solved"
    assert all(isinstance(x, PalmState) for x in r.states)


@pytest.mark.parametrize(
    ("tid", "model"),
    [
        ("rectangular_prism_small/4", "reference"),  # slides only
        ("square_prism/3", "physics"),  # rotations (rolling) and a pivot
    ],
)
def test_unfold_is_admissible_with_palm_steps(tid: str, model: str) -> None:
    """Exact costs-to-go over every reachable node (palm widths included) against unfold."""
    p = make_problem(tid, hand=PALM_HAND, model=model)
    exact, h, finite = _checked_unfold(p, max_nodes=200_000)
    palms = {s.palm for (s, _m) in exact}
    assert len(palms) >= 3  # the palm steps are in the graph
    assert finite > 10
    assert h(p.start, None, None) > 0
    assert (
        not registry()
        .get("heuristic", "unfold")
        .unmet_assumptions(p.primitives, [c.name for c in p.constraints])
    )


def test_palm_steps_are_blocked_at_the_range_with_the_palm_named() -> None:
    p = make_problem("square_prism/1", hand=PALM_HAND)
    widen, narrow = PALM_STEPS
    s = p.start
    for _ in range(3):  # 60 -> 90 mm
        nxt = widen.successor(p.at_state(s), s)
        assert nxt is not None
        s = nxt
    assert s.palm == pytest.approx(0.09)
    assert widen.successor(p.at_state(s), s) is None
    why = widen.blocked(p.at_state(s), s)
    assert why is not None and "palm" in why and "range [30 mm, 90 mm]" in why
    assert narrow.successor(p.at_state(s), s) is not None


def test_palm_path_names_the_width_where_the_chain_breaks() -> None:
    """A palm step is judged along its way: a jump to a width whose way passes widths no
    closed chain holds is cut, and the reason names the palm width there."""
    p = make_problem("square_prism/1", hand=PALM_HAND)
    con = PalmPath()
    s0 = p.start
    near = PalmState(s0.grasp, s0.d_left, s0.d_right, s0.z, 0.07)
    assert con.judge(Step(p.at(0.07), s0, "palm_widen", near, None)) is None
    far = PalmState(s0.grasp, s0.d_left, s0.d_right, s0.z, 0.5)
    why = con.judge(Step(p.at(0.5), s0, "palm_widen", far, None))
    assert why is not None and why.startswith("the palm passing ") and "mm" in why


def test_an_infeasible_actuated_plan_names_the_palm() -> None:
    """An actuated hand's reason says which palm widths held the object, against its range;
    a fixed palm's reason is as it was (no palm clause)."""
    from vftwin.planner.api import plan

    doc = plan("rectangular_prism_small/3", hand=PALM_HAND)
    assert doc.status == "infeasible"
    assert "the palm held the object at " in doc.message
    assert "of its range [30, 90] mm" in doc.message
    assert doc.stats["palm_widths"][0] >= 0.03
    fixed = plan("rectangular_prism_small/3")
    assert fixed.status == "infeasible" and "palm" not in fixed.message
    assert "palm_widths" not in fixed.stats
