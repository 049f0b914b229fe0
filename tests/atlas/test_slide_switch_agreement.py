"""`slide_chain_switch` agrees with the twin. The rectangular prism 30 x 40 mm is wider than
the palm, so its fingers are never parallel and the two closed chains (the object flat on
the left pad, or on the right one) are far apart. A slide along the left finger keeps the
object flat on the right (high) pad; from a grasp held in the left chain (the start's rule)
it first turns the object over to that pad. Where the chains lie more than slide_switch_max
apart the twin drops it or lands it off target, and the constraint refuses those slides; a
switch between chains closer together (here toward the palm) and a slide along the other
finger (no switch) land, and it keeps them. Samples: the atlas (`tools/feasibility_atlas.py
--budget 40`, seeds 0-2, 2026-12-22; its counts, and why switches toward the fingertip keep
the same limit: docs/model.md, section 7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.atlas.agreement import sample, twin_agrees
from vftwin.atlas.sampling import Lattice
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import GraspState
from vftwin.model.hand import load_hand
from vftwin.model.objects import object_from_spec
from vftwin.plugins_builtin.physics import chain_gap, fingers_open_tipward, held_chain

LARGE = "rectangular_prism_large"
CASES = [  # primitive, left face, distal, d_left, d_right, z, refused
    ("slide_left_up", "6", (0, -1, 0), 0.105, 0.085, 0.015, True),
    ("slide_left_up", "5", (0, 1, 0), 0.065, 0.06, 0.005, True),
    ("slide_left_down", "2", (0, 1, 0), 0.09, 0.055, 0.0, False),  # 6.8 deg apart
    ("slide_right_up", "6", (0, 1, 0), 0.085, 0.07, 0.0, False),  # no switch
]


@pytest.mark.parametrize("case", CASES,
                         ids=lambda c: f"{c[0]}-{c[1]}-{'refused' if c[6] else 'kept'}")
def test_the_constraint_refuses_the_chain_switches_the_twin_loses(case):
    prim_name, left, distal, dl, dr, z, refused = case
    lat, s, why = sample(LARGE, prim_name, left, distal, dl, dr, z)
    p = lat.problem
    gap = math.degrees(chain_gap(p, s))
    assert held_chain(p, s, None) == "left"  # the start's rule: the left chain exists
    if refused:
        assert why and why.startswith("constraint slide_chain_switch"), why
        lim = (p.hand.slide_switch_max_tipward if prim_name.endswith("_up")
               else p.hand.slide_switch_max)
        assert gap > math.degrees(lim)
    else:
        assert why is None
    twin_agrees(lat, prim_name, s, why, refused)


def test_the_chain_is_remembered_by_the_search():
    """After a slide along the left finger the object lies on the right pad: a second one
    switches nothing (allowed however far apart the chains are), a slide along the right
    finger then switches back (refused where they are far apart)."""
    lat = Lattice(Catalog().load(LARGE), load_hand("reference"))
    p = lat.problem
    s = GraspState(p.space.grasp_id("6", np.array([0.0, -1.0, 0.0])), 0.1, 0.09, 0.015)
    con = next(c for c in p.constraints if c.name == "slide_chain_switch")
    child = GraspState(s.grasp, s.d_left + 0.005, s.d_right, s.z)
    assert chain_gap(p, s) > p.hand.slide_switch_max
    assert held_chain(p, s, "slide_left_up") == "right"
    assert con.check(p, s, "slide_left_up", child, "slide_left_down") is None
    assert con.check(p, s, "slide_left_up", child, None) is not None
    back = GraspState(s.grasp, s.d_left, s.d_right + 0.005, s.z)
    assert con.check(p, s, "slide_right_up", back, "slide_left_up") is not None
    assert con.check(p, s, "slide_right_up", back, "rotate_cw") is None  # cw: left pad
    memory = con.memory_for(p)
    assert [memory(a, s) for a in (None, "move_up", "slide_left_up", "rotate_ccw", "pivot")] == [
        None, "moved", "right", "right", None]
    # where the chains are close no slide is refused: paths in either chain are one node
    # (the square prism's start: the chains 1.2 deg apart, within both limits)
    from vftwin.planner.api import make_problem

    sq = make_problem("square_prism/1")
    assert chain_gap(sq, sq.start) < min(sq.hand.slide_switch_max,
                                         sq.hand.slide_switch_max_tipward)
    assert con.memory_for(sq)("slide_left_up", sq.start) is None


def test_a_replan_starts_in_the_chain_of_the_step_just_done():
    """The closed loop sets `start_chain` from its last executed step: after a slide along the
    left finger the object lies on the right pad, so the re-plan's first slide along the left
    finger switches nothing."""
    from vftwin.model.objects import StartGrasp, Task
    from vftwin.planner.problem import build_problem

    obj = Catalog().load(LARGE)
    task = Task(obj.name, "replan", StartGrasp("6", "5", (0.0, -1.0, 0.0), 0.105, 0.085, 0.015),
                obj.tasks[sorted(obj.tasks)[0]].goals)
    p = build_problem(obj, task, load_hand("reference"))
    con = next(c for c in p.constraints if c.name == "slide_chain_switch")
    s = p.start
    child = GraspState(s.grasp, s.d_left + 0.005, s.d_right, s.z)
    assert con.check(p, s, "slide_left_up", child, None) is not None
    p.start_chain = "right"
    assert con.check(p, s, "slide_left_up", child, None) is None


def test_a_hand_may_limit_switches_toward_the_fingertip_apart():
    """slide_switch_max_tipward (hand file) judges a switching slide toward the fingertip, the
    palm's limit one toward the palm: at 0.045 rad the large prism's switch 6.8 deg apart is
    refused toward the fingertip and kept toward the palm (docs/model.md, section 7)."""
    import dataclasses

    from vftwin.planner.problem import build_problem

    obj = Catalog().load(LARGE)
    # the opening fingers' own limit (the test below) lifted: only the tipward one judges
    loose = dataclasses.replace(load_hand("reference"), slide_switch_max_opening=3.2)
    base = Lattice(obj, loose).problem
    hand = dataclasses.replace(loose, slide_switch_max_tipward=0.045)
    p = build_problem(base.obj, base.task, hand)
    con = next(c for c in p.constraints if c.name == "slide_chain_switch")
    s = GraspState(p.space.grasp_id("2", np.array([0.0, 1.0, 0.0])), 0.09, 0.055, 0.0)
    assert math.radians(2.6) < chain_gap(p, s) < hand.slide_switch_max
    up = GraspState(s.grasp, s.d_left + 0.005, s.d_right, s.z)
    down = GraspState(s.grasp, s.d_left - 0.005, s.d_right, s.z)
    why = con.check(p, s, "slide_left_up", up, None)
    assert why is not None and "toward the fingertip may switch at most 2.6 deg" in why
    assert con.check(p, s, "slide_left_down", down, None) is None
    # with the opening limit lifted, the reference hand keeps one limit both ways
    g = base.space.grasp_id("2", np.array([0.0, 1.0, 0.0]))
    sb, ub = (GraspState(g, x.d_left, x.d_right, x.z) for x in (s, up))
    assert con.check(base, sb, "slide_left_up", ub, None) is None


OPENING_CASES = [  # object, left face, distal, d_left, d_right, chain gap (deg), refused
    # 35 mm across the hexagon's flats, 40 mm across the large prism: wider than the pads'
    # 30 mm at parallel, the fingers open toward their tips
    ("hexagonal_prism_short", "1", (0, 0, -1), 0.04, 0.05, 4.5, True),
    (LARGE, "2", (0, 1, 0), 0.09, 0.055, 6.8, True),
    # 20 mm across the small prism: the fingers close toward their tips
    ("rectangular_prism_small", "1", (-1, 0, 0), 0.04, 0.05, 4.5, False),
]


@pytest.mark.parametrize("case", OPENING_CASES,
                         ids=lambda c: f"{c[0]}-{'refused' if c[6] else 'kept'}")
def test_a_switch_toward_the_fingertip_with_the_fingers_opening_is_refused(case):
    """A `slide_left_up` from the left chain turns the object over onto the right (high) pad.
    Where the fingers open toward their tips, that pad touches the right face at its
    proximal corner only: the squeeze has no couple to turn the object onto it, so the part
    of the step's 5 mm that the turn makes is not carried (the twin: 0.2-2.3 mm). Such a
    switch is refused beyond slide_switch_max_opening (2 deg), well inside the tipward limit
    (8 deg); the same switch with the fingers closing toward their tips (the pad bears on the
    face's far end) lands, and is kept."""
    name, left, distal, dl, dr, gap_deg, refused = case
    lat, s, why = sample(name, "slide_left_up", left, distal, dl, dr, 0.0)
    p = lat.problem
    assert held_chain(p, s, None) == "left"
    gap = chain_gap(p, s)
    assert math.degrees(gap) == pytest.approx(gap_deg, abs=0.3)
    assert p.hand.slide_switch_max_opening < gap < p.hand.slide_switch_max_tipward
    assert fingers_open_tipward(p, s, "left") is refused
    if refused:
        assert why is not None and "with the fingers opening toward their tips" in why, why
    else:
        assert why is None
    out = twin_agrees(lat, "slide_left_up", s, why, refused)
    if refused:
        assert "carried" in out["why"], out


def test_the_search_remembers_the_chain_beyond_the_opening_limit():
    """A node remembers its chain where the chains lie further apart than the opening limit
    (there a switch is judged: its gap where the fingers open, its reach from the fingertip
    either way; else the slide after it would be judged from the start's rule), and not
    where they lie closer (the square prism's start, 1.2 deg)."""
    from vftwin.planner.api import make_problem

    hex_lat, hs, _ = sample("hexagonal_prism_short", "slide_left_up", "1", (0, 0, -1), 0.04,
                            0.05, 0.0)
    small_lat, ss, _ = sample("rectangular_prism_small", "slide_left_up", "1", (-1, 0, 0),
                              0.04, 0.05, 0.0)
    for lat, s in ((hex_lat, hs), (small_lat, ss)):
        con = next(c for c in lat.problem.constraints if c.name == "slide_chain_switch")
        assert chain_gap(lat.problem, s) > lat.problem.hand.slide_switch_max_opening
        assert con.memory_for(lat.problem)("slide_left_up", s) == "right"
    sq = make_problem("square_prism/1")
    con = next(c for c in sq.constraints if c.name == "slide_chain_switch")
    assert chain_gap(sq, sq.start) < sq.hand.slide_switch_max_opening
    assert con.memory_for(sq)("slide_left_up", sq.start) is None


REACH_CASES = [  # d_left, d_right, refused: slide_left_down from the left chain, 30 x 40 box
    (0.100, 0.120, True),  # the right pad 10 mm in from its tip: dropped
    (0.100, 0.115, False),  # 15 mm: lands
]


@pytest.mark.parametrize("case", REACH_CASES, ids=lambda c: f"d_right-{c[1]}")
def test_a_switch_needs_the_high_pad_in_from_the_fingertip(case):
    """A slide along the left finger from the left chain turns the object over onto the right
    pad. With that pad's contact 10 mm in from its fingertip the turning object comes off
    over the tip (the 30 x 40 x 60 mm box of tools/untuned_catalog.py: its plan `mid` slid
    the right finger up to d = 120 mm and then switched: dropped, 102 deg); at 15 mm it lands.
    slide_switch_min_reach (15 mm) refuses the first and keeps the second."""
    from vftwin.planner import bench_objects as bo

    dl, dr, refused = case
    spec = next(sp for sp in bo.untuned_specs() if sp["name"] == "exact_box")
    lat = Lattice(object_from_spec(spec), load_hand("reference"))
    p = lat.problem
    s = GraspState(p.space.grasp_id("1", np.array([-1.0, 0.0, 0.0])), dl, dr, 0.015)
    assert held_chain(p, s, None) == "left"
    assert chain_gap(p, s) < p.hand.slide_switch_max  # the gap alone allows it
    prim = next(x for x in lat.primitives if x.name == "slide_left_down")
    why = lat.verdict(prim, s)[1]
    if refused:
        assert why is not None and "reaches 10 mm in from the fingertip" in why, why
    else:
        assert why is None
    twin_agrees(lat, "slide_left_down", s, why, refused)


PALM50_ROLL = ["move_up", "slide_left_down", "slide_right_up", "slide_right_up",
               "slide_right_up", "slide_right_up", "rotate_ccw"]


def test_a_move_keeps_the_chain_a_slide_after_it_switches_from(tmp_path):
    """A move holds the fingers where they are: the object stays flat on the pad it lay on
    before the move, which a search node does not remember after it. A slide after a move is
    therefore judged as a switch from the other chain. The 50 mm palm's square_prism/1
    (tests/design/test_validate_hand.py): after the roll (flat on the right pad, the left pad
    10 mm in from its tip) the slide along the right finger switches to the left pad and is
    refused; with a move between them it was allowed (the start's rule said "left"), and in
    the twin that slide turned the object 2.5 deg and the plan dropped it two slides later.
    Moves from the start keep sliding where the chains lie close together."""
    import json

    from vftwin.design.sweep import load_base
    from vftwin.planner.api import make_problem
    from vftwin.planner.replay import replay

    spec = load_base("reference")
    spec.update(name="palm-50mm", palm_width=0.05)
    (tmp_path / "palm50.json").write_text(json.dumps(spec))
    p = make_problem("square_prism/1", hand=str(tmp_path / "palm50.json"))
    _, why = replay(p, PALM50_ROLL + ["slide_right_up"])
    assert why is not None and "constraint slide_chain_switch" in why, why
    _, why_moved = replay(p, PALM50_ROLL + ["move_up", "slide_right_up"])
    assert why_moved is not None and why_moved.startswith("step 8 (slide_right_up): constraint "
                                                          "slide_chain_switch"), why_moved
    # from the start (1.2 deg between the chains) a slide after moves is still a slide
    _, why_start = replay(p, ["move_up", "move_up", "slide_left_down", "slide_right_up"])
    assert why_start is None, why_start
    # a node a move reached remembers it where the chains are far apart, so the search's
    # verdicts do not depend on which path reached the node first: A* and Dijkstra agree
    from vftwin.planner.api import solve

    a = solve(p)
    d = solve(make_problem("square_prism/1", hand=str(tmp_path / "palm50.json")),
              strategy="dijkstra", heuristic="zero")
    assert a.status == d.status == "solved" and a.cost == d.cost
