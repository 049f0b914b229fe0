"""`unfold` never overestimates: checked against exact costs-to-go on every reachable node."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely import Polygon
from shapely.geometry.polygon import orient

from vftwin.planner.api import make_problem
from vftwin.planner.exact import exact_costs_to_go
from vftwin.plugins import registry


def _checked_unfold(p, max_nodes: int = 500_000):
    """The exact costs-to-go of `p`'s reachable nodes, unfold's estimate function, and how many
    of the costs are finite, once unfold is checked to estimate none of them above its cost."""
    exact = exact_costs_to_go(p, max_nodes=max_nodes)
    h = registry().get("heuristic", "unfold").make(p)
    finite = 0
    for (state, _mem), cost in exact.items():
        est = h(state, None, None)
        assert est <= cost + 1e-9, (state, est, cost)
        finite += math.isfinite(cost)
    return exact, h, finite


CASES = [
    ("rectangular_prism_small/4", "reference"),  # slides only
    ("square_prism/3", "reference"),  # rotation and pivot
    ("hexagonal_prism_tall/2", "reference"),  # hexagonal prism: 60-degree rotations, moves
    ("rectangular_prism_curved/2", "reference"),  # moves down and a rotation
    # the physics model: rolling landings (d shifts by the old face's length on one pad),
    # rotations cut by roll_friction and by joint limits along the roll
    ("square_prism/3", "physics"),
    ("hexagonal_prism_tall/2", "physics"),
    ("hexagonal_prism_short/1", "physics"),  # rotations cut by joint limits along the roll
    ("rectangular_prism_curved/1", "physics"),  # 20 x 30 mm: one rotation way is cut
    # the touching closed chain: other finger angles, so other states within the limits
    ("square_prism/3", "physics-touching"),
    ("hexagonal_prism_short/1", "physics-touching"),
]


@pytest.mark.parametrize(("tid", "model"), CASES)
def test_unfold_is_admissible(tid, model):
    p = make_problem(tid, model=model)
    exact, h, finite = _checked_unfold(p)
    assert len(exact) > 100 and finite > 10
    # and it is informative: exact at the start for these tasks' optimal plans is not 0
    assert h(p.start, None, None) > 0


def test_paper_heuristic_is_not_admissible_somewhere():
    p = make_problem("rectangular_prism_small/4", model="reference")
    exact = exact_costs_to_go(p)
    h = registry().get("heuristic", "paper").make(p)
    assert any(h(s, None, None) > c + 1e-9 for (s, _m), c in exact.items() if math.isfinite(c))


# Objects nobody tuned for (tests/planner/conftest.py): an octagonal prism (side 12 mm, no
# length a multiple of 5 mm) and a box from a noisy scan (faces tilted ~0.1 degrees, not
# rectangles in the hand's axes), from on- and off-lattice starts, with slides, rotations
# around the belt and moves. A narrower d range keeps the octagon's move task exhaustive in
# about a second.
UNTUNED = [
    ("octagon/offgrid", None),  # off-lattice start
    ("octagon/around", None),  # rotations both ways around the belt, snapped
    ("octagon/low", (0.085, 0.12)),  # a move down and a rotation
    ("scanned_box/full", None),
    ("scanned_box/mid", None),  # a move up, slides, a rotation on tilted faces
]


@pytest.mark.parametrize("model", ["reference", "physics"])
@pytest.mark.parametrize(("tid", "d_range"), UNTUNED)
def test_unfold_is_admissible_on_untuned_objects(untuned_catalog, tid, d_range, model):
    from vftwin.model.catalog import Catalog
    from vftwin.model.hand import hand_from_spec, load_hand
    from vftwin.planner.problem import build_problem

    hand = load_hand()
    if d_range is not None:
        hand = hand_from_spec({**hand.spec, "d_min": d_range[0], "d_max": d_range[1]})
    obj, task = Catalog([untuned_catalog]).task(tid)
    p = build_problem(obj, task, hand, model=model)
    _, h, finite = _checked_unfold(p, max_nodes=60_000)
    assert finite > 100
    assert h(p.start, None, None) > 0


# Faces that are not rectangles: an octagonal prism (side 30 mm, 40 mm long) grasped on its two
# octagonal end faces (parallel, opposite), so the contact and the goal test are polygon
# clippings and unfold bounds the pads' height by the lattice heights at which the band every
# d shares fits the goal (_strip_intervals), not by the rectangle formula. Goals: the end
# faces' parts above y = 5 mm (three moves up, from on- and off-lattice starts) or the side
# faces one rotation away.
Y = np.array([0.0, 1.0, 0.0])


def _above(obj, face: str, y: float) -> list[list[float]]:
    """The part of a face above height y (along Y), in the face frame."""
    f = obj.faces[face]
    u = np.cross(Y, f.normal)
    u /= np.linalg.norm(u)
    c = f.centroid
    corners = [c + s * u + (t - c @ Y) * Y for s, t in ((-1, y), (1, y), (1, 1), (-1, 1))]
    clip = Polygon(f.to_2d(np.array(corners)))
    part = f.polygon.intersection(orient(clip))
    return [[round(float(x), 9), round(float(v), 9)] for x, v in part.exterior.coords[:-1]]


@pytest.fixture(scope="module")
def octagon_ends():
    from vftwin.model.objects import object_from_spec
    from vftwin.planner import bench_objects as bo

    spec = bo.octagonal_prism_spec("octagon_ends", side=0.03, height=0.04)
    obj = object_from_spec(spec)
    upper = {f"up{f}": (f, _above(obj, f, 0.005)) for f in ("9", "10")}
    sides = {f"side{f}": (f, _above(obj, f, -1.0)) for f in ("3", "7")}
    left, distal = "9", np.array([-1.0, 0.0, 0.0])  # hand normal +Y: rotations reach 3 and 7
    spec = bo.add_task(spec, "upper", left, distal, (0.1, 0.1), 0.005, upper)
    spec = bo.add_task(spec, "upper_offgrid", left, distal, (0.0937, 0.1013), 0.0058, upper)
    spec = bo.add_task(spec, "sides", left, distal, (0.1, 0.1), 0.0, sides)
    return object_from_spec(spec)


# "sides" under physics has no plan: rolling the 72 x 40 mm section needs mu >= 1.81
@pytest.mark.parametrize(("task", "model"), [
    ("upper", "reference"), ("upper_offgrid", "reference"), ("sides", "reference"),
    ("upper", "physics"), ("upper_offgrid", "physics"),
])
def test_unfold_is_admissible_on_polygonal_faces(octagon_ends, task, model):
    from vftwin.model.hand import load_hand
    from vftwin.planner.problem import build_problem

    p = build_problem(octagon_ends, octagon_ends.tasks[task], load_hand(), model=model)
    g = p.space.grasps[p.start.grasp]
    assert {g.left_face, g.right_face} == {"9", "10"}
    assert all(p.space.face_st_box(p.start.grasp, side) is None for side in ("left", "right"))
    exact, h, finite = _checked_unfold(p, max_nodes=60_000)
    assert finite > 100
    start = min(c for (s, _m), c in exact.items() if s == p.start)
    assert 0 < h(p.start, None, None) <= start
    if task != "sides":  # three moves up: the height bound on the octagon is exact here
        assert h(p.start, None, None) == start == 3 * p.step_costs["move"]


# A prism whose opposite faces differ in length and position (issue 28): an equilateral
# triangle cut unevenly at its corners (the benchmark's truncated_triangle), three parallel
# pairs of unequal widths, each face's proximal edge elsewhere along the finger than its
# opposite's. Tasks: a start on side face LEFT (distal SIGN x the face's in-plane direction),
# goals the whole faces K pairs around the belt; costs 3 to 7.
TT_TASKS = {"a": ("2", 1, 1, (0.09, 0.06)), "b": ("3", -1, 2, (0.05, 0.08)),
            "c": ("5", 1, 1, (0.07, 0.07))}


@pytest.fixture(scope="module")
def truncated_triangle():
    from vftwin.model.objects import object_from_spec
    from vftwin.planner import bench_objects as bo

    ring = bo.truncated_triangle_ring(0.045, (0.004, 0.008, 0.012))
    spec = bo._build("tt_adm", bo._ring_shape(ring, 0.06))
    obj = object_from_spec(spec)
    sides = bo.side_faces(obj)
    for name, (left, sign, k, d) in TT_TASKS.items():
        u = sign * bo.unit(np.cross(obj.faces[left].normal, bo.AXIS))
        nb = sides[(sides.index(left) + k) % len(sides)]
        goals = {f"{name}{j}": (f, bo.face_box_region(obj, f, (0.0, 1.0), (-1.0, 1.0)))
                 for j, f in enumerate((nb, obj.opposite_face(nb)))}
        spec = bo.add_task(spec, name, left, u, d, 0.0, goals)
    return object_from_spec(spec)


@pytest.mark.parametrize(("task", "model"), [
    ("a", "reference"), ("a", "physics"), ("b", "physics"), ("c", "physics-touching"),
])
def test_unfold_is_admissible_on_unequal_opposite_faces(truncated_triangle, task, model):
    from vftwin.model.hand import load_hand
    from vftwin.planner.problem import build_problem

    obj = truncated_triangle
    p = build_problem(obj, obj.tasks[task], load_hand(), model=model)
    g = p.space.grasps[p.start.grasp]
    lengths = {f: np.ptp(obj.faces[f].vertices @ g.distal) for f in (g.left_face, g.right_face)}
    offset = p.space.proximal_edge(g.id, "right") - p.space.proximal_edge(g.id, "left")
    assert abs(lengths[g.left_face] - lengths[g.right_face]) > 1e-3 and abs(offset) > 1e-3
    exact, h, finite = _checked_unfold(p, max_nodes=60_000)
    assert len(exact) > 300
    start = min(c for (s, _m), c in exact.items() if s == p.start)
    assert finite > 300 and 0 < h(p.start, None, None) <= start < math.inf
