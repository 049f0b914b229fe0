"""A task's goal tables are keyed by grasp id, so they belong to one grasp space: a space the
cache rebuilt after evicting it (its grasps numbered in another order) must not get the old
one's tables (in long processes that gave plans without their rotation, or with no step)."""

from __future__ import annotations

from vftwin.model.grasp import GraspSpace
from vftwin.planner import reuse
from vftwin.planner.api import make_problem

TASK = "hexagonal_prism_tall/3"


def test_a_rebuilt_grasp_space_gets_its_own_goal_tables() -> None:
    reuse.clear()
    p1 = make_problem(TASK)
    want = p1.overlaps(p1.start)
    g1 = p1.space.grasps[p1.start.grasp]
    # the cache drops the space (as its LRU does past 16 spaces) but keeps the task tables;
    # the new space meets other grasps first, so the start's grasp gets another number
    k = (reuse.object_key(p1.obj), reuse.hand_key(p1.hand))
    reuse.SPACES.clear()
    sp = GraspSpace(p1.obj, p1.hand)
    for fid in p1.obj.faces:
        opp = sp.opposite(fid)
        if opp is None or fid == g1.left_face:
            continue
        for d in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)):
            try:
                sp.grasp_id(fid, d)
            except Exception:
                continue
    reuse.SPACES.put(k, sp)
    p2 = make_problem(TASK)
    assert p2.space is sp
    assert p2.start.grasp != p1.start.grasp  # the numbering differs: the test means something
    assert p2.overlaps(p2.start) == want
    assert p2.reuse_key != p1.reuse_key  # heuristics are per space too
    reuse.clear()


def test_a_distal_within_the_angle_tolerance_of_a_face_direction_is_that_direction() -> None:
    """Which of two nearly equal distals became the grasp depended on which was asked for
    first: a closed-loop re-plan from a measured distal 0.018 deg off left that distal in the
    grasp space cached on disk, and later plans of the task started from it."""
    import numpy as np

    from vftwin.model.catalog import Catalog
    from vftwin.model.hand import load_hand

    obj = Catalog([]).load("hexagonal_prism_short")
    measured = (-0.99999995, 0.0, 0.00031535)
    for order in ((measured, (-1.0, 0.0, 0.0)), ((-1.0, 0.0, 0.0), measured)):
        space = GraspSpace(obj, load_hand("reference"))
        ids = [space.grasp_id("1", d) for d in order]
        assert ids[0] == ids[1]
        assert space.grasps[ids[0]].distal.tolist() == [-1.0, 0.0, 0.0]
    # a direction of no edge's stays as asked (45 deg to the face's edges)
    space = GraspSpace(obj, load_hand("reference"))
    g = space.grasps[space.grasp_id("1", (-np.sqrt(0.5), 0.0, np.sqrt(0.5)))]
    assert abs(abs(float(g.distal[0])) - np.sqrt(0.5)) < 1e-9
