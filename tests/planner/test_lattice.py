"""The state lattice: closed under every primitive, snaps bounded and recorded, reuse."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vftwin.errors import InfeasibleError
from vftwin.model.catalog import Catalog
from vftwin.model.grasp import SIN_TOL
from vftwin.planner import reuse
from vftwin.planner.api import make_problem, plan, replay, solve
from vftwin.planner.exact import reachable_graph
from vftwin.planner.planfile import build_plan
from vftwin.planner.search import SearchResult

RES = 0.005
AROUND = ["rotate_ccw", "slide_left_down", "slide_left_down", "slide_right_up", "slide_right_up"]


def _problem(cat, tid: str):
    return make_problem(tid, catalog_dirs=[cat])


def test_reachable_set_is_closed_on_the_octagon(untuned_catalog):
    """From an off-lattice start every reachable state that can be expanded is on the grid of
    its grasp, and the reachable set is finite (the exhaustive enumeration ends)."""
    p = _problem(untuned_catalog, "octagon/offgrid")
    graph = reachable_graph(p, max_nodes=50_000)
    assert 500 < len(graph) < 5_000
    grasps = {k[0].grasp for k in graph if k[1] != (True,)}
    # grasps of the belt only, one per side face: no new grasp, no new grid
    faces = {p.space.grasps[g].left_face for g in grasps}
    assert len(faces) == len(grasps) >= 3
    assert all(abs(p.space.grasps[g].normal_h[2]) > 1 - 1e-9 for g in grasps)
    for state, mem in graph:
        if mem == (True,):  # after a pivot: never expanded, so never snapped
            continue
        assert p.lattice.snap(state)[1].size == 0.0, state


def test_rotations_around_the_octagon_snap_at_most_half_a_step(untuned_catalog):
    p = _problem(untuned_catalog, "octagon/around")
    rot = {pr.name: pr for pr in p.primitives}["rotate_ccw"]
    s = p.start
    snaps = []
    for _ in range(8):  # once around the belt: back on the start grasp's own grid
        raw = rot.landing(p, s)
        s, snap = p.lattice.snap(raw)
        snaps.append(snap)
        assert snap.size <= RES / 2 + 1e-12
        assert p.lattice.snap(s)[1].size == 0.0  # idempotent
    assert s.grasp == p.start.grasp
    assert any(sn.size > 1e-6 for sn in snaps)  # 12 mm faces: some rotation must snap
    for side in ("d_left", "d_right"):
        k = (getattr(s, side) - getattr(p.start, side)) / RES
        assert abs(k - round(k)) < 1e-6  # on the start's grid


def test_plan_file_records_each_snap_and_the_polygon_it_tests(untuned_catalog):
    p = _problem(untuned_catalog, "octagon/around")
    actions = AROUND * 5  # the fifth rotation crosses to the far side of the belt: snapped
    states, failure = replay(p, actions)
    assert failure is None
    r = SearchResult("partial", actions, states, 0.0, {})
    doc = build_plan(p, r, strategy="astar", heuristic="unfold", weight=1.0).to_json()
    snapped = [st for st in doc["steps"] if any(abs(v) > 1e-9 for v in st["snap"].values())]
    assert snapped and all(st["primitive"] == "rotate_ccw" for st in snapped)
    prims = {pr.name: pr for pr in p.primitives}
    for i, st in enumerate(doc["steps"]):
        assert set(st["snap"]) == {"d_left", "d_right", "z"}
        assert max(abs(v) for v in st["snap"].values()) <= RES / 2 + 1e-12
        after = states[i + 1]
        assert st["after"]["state"]["d_left"] == after.d_left
        raw = getattr(prims[st["primitive"]], "landing", lambda *_: None)(p, states[i])
        if raw is not None:
            assert after.d_left == pytest.approx(raw.d_left + st["snap"]["d_left"], abs=1e-9)
            assert after.d_right == pytest.approx(raw.d_right + st["snap"]["d_right"], abs=1e-9)
        # the polygon in the file is the one the goal test measures
        for side in ("left", "right"):
            c = p.space.contact(after.grasp, side, after.d(side), after.z)
            assert st["after"]["contact"][side]["polygon"] == c.coords()
            assert st["after"]["contact"][side]["area"] == pytest.approx(c.area, abs=1e-9)
            assert st["after"]["overlap"][side] == pytest.approx(
                p.overlap(after.grasp, side, after.d(side), after.z), abs=1e-6
            )


@pytest.mark.parametrize(("tid", "model"), [
    ("rectangular_prism_small/1", "reference"), ("hexagonal_prism_tall/1", "reference"),
    ("hexagonal_prism_tall/1", "physics"), ("square_prism/1", "physics"),
    ("rectangular_prism_curved/1", "physics"),  # a rotation of a 20 x 30 mm box, rolled
])
def test_paper_objects_never_snap(tid, model):
    doc = plan(tid, model=model)
    assert any(st.family == "rotate" for st in doc.steps)
    assert doc.status == "solved"
    assert all(st.snap is not None and st.snap.to_json() == {"d_left": 0.0, "d_right": 0.0,
                                                             "z": 0.0} for st in doc.steps)


# offgrid and full under physics: the exact box's best rotations end 0.048 and 0.049 rad
# from the right joint limit, inside roll_end_margin (0.05), the scanned box's 0.051 and
# 0.050 rad, outside: a knife edge of the margin, not of the lattice (a face tilted 0.1 deg
# moves the traced end 0.001 rad), so those cases run with the reference model only. (full
# under physics reached the knife edge with issue 28's slide_chain_switch limits, which
# refuse the exact box's other 9-cost plans; a tolerance on the margin that closed it,
# 0.0025 rad, reordered five paper plans and cost twin_robustness a trial.)
@pytest.mark.parametrize(("task", "model"), [
    ("full", "reference"), ("upper", "reference"), ("offgrid", "reference"),
    ("upper", "physics"),
])
def test_scanned_box_gives_the_exact_boxs_answer(untuned_catalog, task, model):
    """Faces tilted ~0.1 degrees make one belt of four grasps, as on the exact box, and the
    search is decided well within a node budget (a lattice that did not close would not)."""
    out = {}
    for name in ("scanned_box", "exact_box"):
        p = make_problem(f"{name}/{task}", catalog_dirs=[untuned_catalog], model=model)
        r = solve(p, node_budget=20_000)
        assert r.status in ("solved", "infeasible")
        out[name] = (r.status, r.cost)
        belt = {p.start.grasp}
        g = p.start.grasp
        for _ in range(4):
            g = p.space.rotation(g, True)[0]
            belt.add(g)
        assert len(belt) == 4 and g == p.start.grasp
    assert out["scanned_box"] == out["exact_box"]


@pytest.mark.parametrize("task", ["upper", "high"])
def test_octagon_infeasible_tasks_are_decided(untuned_catalog, task):
    r = solve(_problem(untuned_catalog, f"octagon/{task}"), node_budget=20_000)
    assert r.status == "infeasible"


@pytest.mark.parametrize("task", ["full", "offgrid", "around"])
def test_astar_equals_dijkstra_on_the_octagon(untuned_catalog, task):
    a = solve(_problem(untuned_catalog, f"octagon/{task}"))
    d = solve(_problem(untuned_catalog, f"octagon/{task}"), strategy="dijkstra", heuristic="zero")
    assert a.status == d.status == "solved"
    assert a.cost == d.cost


def test_grasps_merge_within_the_face_tolerance(untuned_catalog):
    p = _problem(untuned_catalog, "octagon/full")
    g = p.space.grasps[p.start.grasp]
    n = p.obj.faces[g.left_face].normal
    tilt = 0.5 * math.asin(SIN_TOL)
    near = math.cos(tilt) * g.distal + math.sin(tilt) * g.normal_h
    assert p.space.grasp_id(g.left_face, near) == g.id
    far = math.cos(2.5 * tilt) * g.distal + math.sin(2.5 * tilt) * g.normal_h
    assert p.space.grasp_id(g.left_face, far) != g.id
    with pytest.raises(InfeasibleError):
        p.space.grasp_id(g.left_face, g.distal + 0.1 * n)


def test_second_plan_reuses_and_a_changed_object_does_not(untuned_catalog, tmp_path):
    reuse.clear()
    first = solve(_problem(untuned_catalog, "octagon/full"))
    again = solve(_problem(untuned_catalog, "octagon/full"))
    assert first.stats["reused"] == []
    assert {"grasp_space", "goal_tables", "heuristic:unfold"} <= set(again.stats["reused"])
    assert again.cost == first.cost and again.actions == first.actions
    # another start on the same grid reuses the heuristic's tables too; another task's goals
    # only the grasp space
    other = solve(_problem(untuned_catalog, "octagon/upper"))
    assert "grasp_space" in other.stats["reused"] and "goal_tables" not in other.stats["reused"]
    # a changed object under the same name: nothing is reused
    obj, task = Catalog([untuned_catalog]).task("octagon/full")
    from vftwin.model.objects import object_from_spec
    from vftwin.planner.problem import build_problem

    spec = {**obj.spec}
    spec["faces"] = {
        k: {**f, "vertices": (np.array(f["vertices"]) * 1.01).round(9).tolist()}
        for k, f in obj.spec["faces"].items()
    }
    changed = object_from_spec(spec)
    from vftwin.model.hand import load_hand

    r = solve(build_problem(changed, changed.tasks["full"], load_hand()))
    assert "grasp_space" not in r.stats["reused"]
