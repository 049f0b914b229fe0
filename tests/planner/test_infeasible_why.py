"""Infeasible, and why (issue 9): what the search cut (`pruned_by`), the start's blocked
primitives with their reasons, the closest state, and the one line of `vftwin plan`.

Objects authored here: a 45 mm cube (too short for moves and the pivot) and a 70 mm tall
hexagonal prism, 30 mm across flats (moves need 40 mm, the pivot 60 mm, the pads start at
35 mm); plus the catalog's `rectangular_prism_large/2` (infeasible in the paper too). Only the
reasons of the slides, moves and pivot are pinned word for word: the rotations' reasons and
constraints belong to the rotation model.
"""

from __future__ import annotations

import json
import math
from collections import deque
from pathlib import Path

import numpy as np
import pytest

from vftwin.model.grasp import GraspState
from vftwin.model.hand import Hand
from vftwin.model.objects import object_from_spec
from vftwin.planner import bench_objects as bo
from vftwin.planner import explain
from vftwin.planner.api import make_problem, plan, replay, solve
from vftwin.planner.problem import build_problem
from vftwin.planner.search import history_memory
from vftwin.schemas import PlanFile, parse
from vftwin.storage import atomic_write_text

MOVES_45 = ("a move needs the pad centre 40 mm above the table; it is at 22.5 mm and this "
            "45 mm tall object allows at most 30 mm")
PIVOT_45 = ("the pivot needs the pad centre 60 mm above the table; it is at 22.5 mm and this "
            "45 mm tall object allows at most 30 mm")
MOVES_70 = "a move needs the pad centre 40 mm above the table; it is at 35 mm"
PIVOT_70 = ("the pivot needs the pad centre 60 mm above the table; it is at 35 mm and this "
            "70 mm tall object allows at most 55 mm")
MOVES_LARGE = ("a move needs the pad centre 40 mm above the table; it is at 20 mm and this "
               "40 mm tall object allows at most 25 mm")
SLIDES = ["slide_left_up", "slide_left_down", "slide_right_up", "slide_right_down"]


def _write(catalog: Path, spec: dict) -> None:
    folder = catalog / spec["name"]
    folder.mkdir(parents=True)
    atomic_write_text(folder / "object.json", json.dumps(spec, indent=1) + "\n")


def _top_goal_task(spec: dict) -> dict:
    """A goal on the top face (no pad touches it: the start's rotations go round the sides)."""
    obj = object_from_spec(json.loads(json.dumps(spec)))
    top = next(f for f, face in obj.faces.items() if face.normal[2] > 0.9)
    poly = [[round(float(x), 9), round(float(y), 9)]
            for x, y in obj.faces[top].polygon.exterior.coords[:-1]]
    st = spec["tasks"]["full"]["start"]
    return bo.add_task(spec, "top", st["left_face"], np.array(st["distal"]),
                       (st["d_left"], st["d_right"]), st["z"], {"top_goal": (top, poly)})


@pytest.fixture(scope="module")
def why_catalog(tmp_path_factory) -> Path:
    from vftwin.authoring.build import regular_prism_shape

    cat = tmp_path_factory.mktemp("why_catalog")
    box = bo.box_spec("box_45", 0.045, 0.045, 0.045)
    box = bo.neighbour_task(box, "full")  # goals: the whole neighbouring faces
    box = bo.neighbour_task(box, "upper", t_lim=(0.0, 1.0))  # their upper halves
    _write(cat, _top_goal_task(box))
    hexa = bo._build("hex_70", regular_prism_shape(6, 0.03 * math.tan(math.pi / 6), 0.07, None))
    _write(cat, bo.neighbour_task(hexa, "upper", t_lim=(0.0, 1.0)))
    return cat


def test_a_45_mm_box_is_too_short_for_moves_and_the_pivot(why_catalog):
    doc = plan("box_45/upper", catalog_dirs=[why_catalog]).to_json()
    st = doc["stats"]
    assert doc["status"] == "infeasible"
    b = st["blocked_at_start"]
    assert b["move_up"] == {"family": "move", "by": "own rule", "reason": MOVES_45}
    assert b["move_down"] == {"family": "move", "by": "own rule", "reason": MOVES_45}
    assert b["pivot"] == {"family": "pivot", "by": "own rule", "reason": PIVOT_45}
    # 45 mm across, wider than the pads' 30 mm at parallel: the fingers open toward their
    # tips, and the switch onto the right pad toward the fingertip is the physics model's
    # (slide_chain_switch, slide_switch_max_opening); the other slides are allowed
    assert b["slide_left_up"]["by"] == "slide_chain_switch"
    assert "with the fingers opening toward their tips" in b["slide_left_up"]["reason"]
    assert set(SLIDES) - {"slide_left_up"} <= set(st["allowed_at_start"])
    assert st["pruned_by"] == {explain.DEAD_END: 1}  # unfold proves it at the start
    assert doc["message"].startswith("infeasible (the heuristic's lower bound is infinite")
    assert f"every move from the start is blocked by its own rule: {MOVES_45};" in doc["message"]
    assert f"the pivot is blocked at the start by its own rule: {PIVOT_45}" in doc["message"]
    assert doc["message"].endswith("closest: overlap 0.00/0.00 after 0 steps")
    assert st["closest"]["steps"] == 0 and st["closest"]["overlap"] == {"left": 0.0, "right": 0.0}


def test_a_70_mm_hexagonal_prism_cannot_raise_its_pads_to_pivot(why_catalog):
    doc = plan("hex_70/upper", catalog_dirs=[why_catalog]).to_json()
    b = doc["stats"]["blocked_at_start"]
    assert doc["status"] == "infeasible"
    assert b["pivot"]["reason"] == PIVOT_70 and b["move_up"]["reason"] == MOVES_70
    assert f"every move from the start is blocked by its own rule: {MOVES_70};" in doc["message"]
    assert PIVOT_70 in doc["message"]
    # what blocks is the height of the pads, not the slides
    assert not set(SLIDES) & set(b)


def test_rectangular_prism_large_2_is_blocked_in_every_state(capsys):
    # the 30 x 40 mm prism's chains lie 9.5 deg apart at the start: slide_chain_switch cuts
    # the slides along the left finger there, and the search ends after a few states
    doc = plan("rectangular_prism_large/2").to_json()
    assert doc["status"] == "infeasible"
    assert doc["stats"]["blocked_at_start"]["slide_left_up"]["by"] == "slide_chain_switch"
    assert "slide_chain_switch blocked" in doc["message"]
    doc = plan("rectangular_prism_large/2", disabled_constraints=["slide_chain_switch"]).to_json()
    st = doc["stats"]
    n = st["expanded"]
    assert doc["status"] == "infeasible" and n > 100
    for prim in ("move_up", "move_down", "pivot"):  # in every state the search expanded
        assert st["pruned_by"][explain.own_rule(prim)] == n
    assert st["blocked_at_start"]["move_up"]["reason"] == MOVES_LARGE
    assert {"rotate_cw", "rotate_ccw"} <= set(st["blocked_at_start"])
    assert st["pruned_examples"]["workspace"].startswith("d_")
    # under the physics model some rotations are cut by roll_joint_limits (or workspace),
    # the rest by their own rule: no single cause cuts every rotation
    assert st["pruned_by"]["roll_joint_limits"] > 0
    assert f"the search expanded {n} states, in all: every move and the pivot" in doc["message"]
    assert "every rotation from the start is blocked" in doc["message"]


def test_a_goal_on_a_face_no_pad_touches(why_catalog):
    doc = plan("box_45/top", catalog_dirs=[why_catalog]).to_json()
    u = doc["stats"]["unreachable_goals"]
    assert doc["status"] == "infeasible"
    assert u == {"goals": {"top_goal": "5"}, "touchable_faces": ["1", "2", "3", "4"]}
    assert ("no pad can ever touch the face of goal top_goal on face 5 (the start's rotations "
            "reach faces 1, 2, 3, 4 only);") in doc["message"]
    # the side goals of the same box are on touchable faces: no such clause
    assert "unreachable_goals" not in plan("box_45/full", catalog_dirs=[why_catalog]).stats


def _brute_force(problem) -> tuple[dict[str, int], dict]:
    """Every node reachable from the start (state, what its last action leaves in memory),
    each expanded once, every primitive tried: the cuts counted as the search counts them."""
    memory = history_memory(problem)
    k0 = (problem.start, memory(None, problem.start))
    last = {k0: None}
    cost = {k0: 0.0}
    counts: dict[str, int] = {}
    q = deque([k0])
    while q:
        key = q.popleft()
        for prim in problem.primitives:
            child = prim.successor(problem, key[0])
            if child is None:
                counts[prim.name + " (own rule)"] = counts.get(prim.name + " (own rule)", 0) + 1
                continue
            bad = next((c.name for c in problem.constraints
                        if c.check(problem, key[0], prim.name, child, last[key])), None)
            if bad:
                counts[bad] = counts.get(bad, 0) + 1
                continue
            ck = (child, memory(prim.name, child))
            if ck not in last:
                last[ck] = prim.name
                cost[ck] = cost[key] + prim.cost(problem)
                q.append(ck)
    return counts, cost


@pytest.mark.parametrize("task", ["box_45/full", "hex_70/upper"])
def test_pruned_by_counts_match_a_brute_force_count(why_catalog, task):
    problem = make_problem(task, catalog_dirs=[why_catalog])
    r = solve(problem, strategy="dijkstra", heuristic="zero")  # expands every reachable node
    counts, reached = _brute_force(make_problem(task, catalog_dirs=[why_catalog]))
    assert r.status == "infeasible" and r.stats["expanded"] == len(reached)
    assert r.stats["pruned_by"] == dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))
    assert sum(counts.values()) + r.stats["generated"] == len(problem.primitives) * len(reached)
    # closest: no reached state has more goal overlap; its actions replay to its overlap
    c = r.stats["closest"]
    best = max(sum(problem.overlaps(k[0]).values()) for k in reached)
    assert sum(c["overlap"].values()) == pytest.approx(best, abs=1e-6)
    states, failure = replay(problem, c["actions"])
    assert failure is None
    assert problem.overlaps(states[-1]) == pytest.approx(c["overlap"], abs=1e-6)
    if task == "hex_70/upper":  # rotations reach the goals' faces: half of each pad in goal
        assert best > 0.5


def test_slide_blocked_names_the_joint_angle_it_would_need(why_catalog):
    problem = make_problem("box_45/full", catalog_dirs=[why_catalog])
    slide = next(p for p in problem.primitives if p.name == "slide_left_down")
    s = problem.start
    free = GraspState(s.grasp, 0.085, s.d_right, s.z)
    assert slide.successor(problem, free) is not None and slide.blocked(problem, free) is None
    at = GraspState(s.grasp, 0.075, s.d_right, s.z)
    assert slide.successor(problem, at) is None
    why = slide.blocked(problem, at)
    assert why.startswith("slide_left_down to d_left = 70 mm: holding this 45 mm wide object "
                          "at d_left = 70 mm, d_right = 100 mm (the object fixed to the right "
                          "pad) needs theta_left = ")
    assert why.endswith(", above its limit 2.37 rad")
    need = float(why.split("theta_left = ")[1].split(" rad")[0])
    assert need > problem.hand.theta_left_max
    # a hand whose limit is that angle (+ its rounding) slides there: the limit is the reason
    wider = Hand.from_spec({**problem.hand.spec, "theta_left_max": need + 0.006})
    problem2 = build_problem(problem.obj, problem.task, wider)
    assert slide.successor(problem2, at) is not None


def test_blocked_is_none_where_the_primitive_applies(why_catalog):
    problem = make_problem("hex_70/upper", catalog_dirs=[why_catalog])
    by = {p.name: p for p in problem.primitives}
    s = problem.start
    mid = GraspState(s.grasp, s.d_left, s.d_right, 0.015)  # pad centre 50 mm up
    high = GraspState(s.grasp, s.d_left, s.d_right, 0.025)  # 60 mm: the pad's top 5 mm over
    for name, at in (("move_up", mid), ("move_down", mid), ("slide_left_up", mid),
                     ("pivot", high)):
        assert by[name].successor(problem, at) is not None
        assert by[name].blocked(problem, at) is None
    top = GraspState(s.grasp, s.d_left, s.d_right, 0.02)  # pad top at the object's top
    assert by["move_up"].blocked(problem, top) == ("move_up would put the pad past the object's "
                                                   "top (its top edge 5 mm above it)")
    low = GraspState(s.grasp, s.d_left, s.d_right, 0.005)  # 40 mm: moving down leaves 35 mm
    assert by["move_down"].blocked(problem, low) == ("move_down would bring the pad centre to "
                                                     "35 mm above the table; moves need 40 mm")


def test_partial_results_carry_the_explanation_too():
    doc = plan("square_prism/1", node_budget=3).to_json()
    st = doc["stats"]
    assert doc["status"] == "partial"
    assert {"pruned_by", "closest", "blocked_at_start", "allowed_at_start"} <= set(st)
    assert st["closest"]["steps"] == len(st["closest"]["actions"])
    n_prims = len(st["blocked_at_start"]) + len(st["allowed_at_start"])
    cuts = sum(n for k, n in st["pruned_by"].items() if k != explain.DEAD_END)
    assert cuts + st["generated"] == n_prims * st["expanded"]  # dead ends are generated


def test_vftwin_plan_prints_one_line_and_json(cli, tmp_path):
    code, out, err = cli("plan", "rectangular_prism_large/2")
    assert code == 3 and out == "" and err.count("\n") == 1  # the answer is an error line
    assert err.startswith("error: rectangular_prism_large/2: infeasible: every rotation from "
                          "the start")
    assert MOVES_LARGE in err and "closest: overlap 0.00/0.00 after 0 steps" in err
    f = tmp_path / "plan.json"
    code, out, err = cli("plan", "rectangular_prism_large/2", "--json", "-o", f)
    doc = json.loads(out)
    assert code == 3 and doc["status"] == "infeasible" and doc["message"].startswith("infeasible")
    assert {"pruned_by", "blocked_at_start", "allowed_at_start", "pruned_examples",
            "closest"} <= set(doc["stats"])
    written = json.loads(f.read_text())
    assert parse(PlanFile, written, str(f)).stats["pruned_by"] == doc["stats"]["pruned_by"]


def test_a_plugin_primitive_keeps_the_goal_clause_when_it_keeps_faces(why_catalog):
    """A primitive of a family the planner does not know may change the faces (a regrasp
    does): the unreachable-goal rule then says nothing, unless it declares keeps_faces."""
    from dataclasses import dataclass

    from vftwin.planner.api import make_problem

    problem = make_problem("box_45/top", catalog_dirs=[why_catalog])
    start = problem.start

    @dataclass(frozen=True)
    class Nudge:
        keeps_faces: bool
        name: str = "nudge"
        family: str = "nudge"

    base = list(problem.primitives)
    found = explain.unreachable_goals(problem, start)
    assert found is not None and found["goals"] == {"top_goal": "5"}
    try:
        problem.primitives = [*base, Nudge(keeps_faces=True)]
        assert explain.unreachable_goals(problem, start) == found
        problem.primitives = [*base, Nudge(keeps_faces=False)]
        assert explain.unreachable_goals(problem, start) is None
    finally:
        problem.primitives = base


def test_goals_that_no_grasp_can_reach_are_named(tmp_path):
    """A single goal region (both pads must end in goals, on opposite faces) and goal regions
    too small for any contact the planner allows: said in the one line, whatever the start."""
    box = bo.box_spec("box_45", 0.045, 0.045, 0.045)
    box = bo.neighbour_task(box, "full")
    st = box["tasks"]["full"]["start"]
    goals = [box["regions"][g] for g in box["tasks"]["full"]["goals"]]
    goal_faces = [g["face"] for g in goals]

    def tiny(region: dict) -> list[list[float]]:  # 4 x 4 mm at the region's centre: 16 mm²
        cx, cy = np.mean(np.asarray(region["polygon"], dtype=float), axis=0)
        return [[cx + dx, cy + dy] for dx, dy in ((0, 0), (0.004, 0), (0.004, 0.004),
                                                  (0, 0.004))]

    args = (st["left_face"], np.array(st["distal"]), (st["d_left"], st["d_right"]), st["z"])
    box = bo.add_task(box, "one", *args, {"only": (goal_faces[0], goals[0]["polygon"])})
    box = bo.add_task(box, "tiny", *args, {"t1": (goal_faces[0], tiny(goals[0])),
                                           "t2": (goal_faces[1], tiny(goals[1]))})
    _write(tmp_path, box)
    one = plan("box_45/one", catalog_dirs=[tmp_path]).to_json()
    assert one["status"] == "infeasible"
    assert one["stats"]["goal_problems"] == {"no_opposite_pair": {"faces": [goal_faces[0]],
                                                                  "opposite": [goal_faces[1]]}}
    assert (f"the goals are on face {goal_faces[0]} only: both pads must end in goal regions on "
            f"opposite faces (add a goal region on face {goal_faces[1]})") in one["message"]
    small = plan("box_45/tiny", catalog_dirs=[tmp_path]).to_json()
    assert small["status"] == "infeasible"
    assert set(small["stats"]["goal_problems"]["too_small"]["regions"]) == {"t1", "t2"}
    assert "goal regions t1 (16 mm²), t2 (16 mm²) cannot hold a contact" in small["message"]
    full = plan("box_45/full", catalog_dirs=[tmp_path])
    assert "goal_problems" not in full.stats
