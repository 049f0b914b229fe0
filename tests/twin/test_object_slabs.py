"""A mesh object's collision shape is its hull cut into slabs across z (`TwinParams.object_slab`,
vftwin/twin/shapes.py `slabs`): Bullet makes one contact manifold per convex shape, and on a
single hull a held face touched the pad at 1-3 points where a box touches it at 4."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest
import trimesh

from tests.twin.handplans import make_plan
from vftwin.errors import InputError
from vftwin.model.catalog import Catalog
from vftwin.model.hand import Hand
from vftwin.model.objects import object_from_spec
from vftwin.twin.executor import Execution, establish_grasp
from vftwin.twin.grasp_frames import Pose
from vftwin.twin.params import TwinParams
from vftwin.twin.plan_check import check_plan
from vftwin.twin.shapes import object_shape, slabs
from vftwin.twin.trial import grasp_poses
from vftwin.twin.world import World


@pytest.mark.parametrize(("name", "count"), [("hexagonal_prism_tall", 8),
                                             ("hexagonal_prism_short", 3),
                                             ("rectangular_prism_curved", 8)])
def test_the_slabs_are_the_hull_cut_across_z(name: str, count: int) -> None:
    v = object_shape(Catalog([]).load(name)).vertices
    parts = slabs(v, 0.01)
    assert len(parts) == count
    hull = trimesh.convex.convex_hull(v)
    vols = [trimesh.convex.convex_hull(p).volume for p in parts]
    assert sum(vols) == pytest.approx(hull.volume, rel=1e-9)  # no gap, no overlap
    assert min(vols) == pytest.approx(max(vols), rel=1e-6)  # a prism: equal slabs
    assert slabs(v, 0.0)[0].shape == trimesh.convex.convex_hull(v).vertices.shape


def _held_contacts(object_slab: float) -> tuple[int, int]:
    """Contact points on each high pad right after the curved prism is grasped."""
    plan = make_plan("rectangular_prism_curved", "1", [])
    obj = object_from_spec(plan["object_spec"])
    tp = TwinParams.from_dict(0, plan["hand_spec"], {"object_slab": object_slab})
    rec = check_plan(plan)
    hp, op = grasp_poses(obj, rec.start, Hand.from_spec(plan["hand_spec"]), tp)
    w = World.build(obj, plan["hand_spec"], tp, "floating",
                    Pose(hp.R, hp.t + np.array([0, 0, 0.03])), op, visuals=False)
    try:
        shapes = pb.getCollisionShapeData(w.object_id, -1, physicsClientId=w.client)
        assert len(shapes) == (8 if object_slab > 0 else 1)
        establish_grasp(Execution(w, rec), rec.start, hp)
        return tuple(len(w.contacts(side)) for side in ("left", "right"))  # type: ignore
    finally:
        w.close()


def test_a_held_face_touches_the_pad_at_more_points_with_slabs() -> None:
    one = _held_contacts(0.0)
    cut = _held_contacts(0.01)
    assert min(cut) >= 4  # the pad covers 30 mm of the 80 mm prism: three slabs at least
    assert min(cut) > max(one)


def test_a_negative_thickness_is_refused_in_words() -> None:
    with pytest.raises(InputError, match="object_slab must be a thickness >= 0 m"):
        TwinParams.from_dict(0, {}, {"object_slab": -0.01})


def _long_hexagonal_prism(length: float) -> np.ndarray:
    ring = [(0.015 * np.cos(a), 0.015 * np.sin(a)) for a in np.arange(6) * np.pi / 3]
    return np.array([[x, y, z] for z in (-length / 2, length / 2) for x, y in ring])


def test_a_long_object_keeps_collision_over_its_whole_length() -> None:
    """PyBullet keeps at most 16 shapes of a compound: a 300 mm prism in 10 mm slabs (30) lost
    its upper 140 mm of collision; the slabs are made thicker instead."""
    from vftwin.twin.shapes import MAX_COMPOUND_SHAPES
    from vftwin.twin.world import _slab_shapes

    v = _long_hexagonal_prism(0.3)
    parts = slabs(v, 0.01)
    assert len(parts) == MAX_COMPOUND_SHAPES
    vols = [trimesh.convex.convex_hull(p).volume for p in parts]
    assert sum(vols) == pytest.approx(trimesh.convex.convex_hull(v).volume, rel=1e-9)
    c = pb.connect(pb.DIRECT)
    try:
        body = pb.createMultiBody(0.1, _slab_shapes(c, parts), physicsClientId=c)
        assert len(pb.getCollisionShapeData(body, -1, physicsClientId=c)) == len(parts)
        lo, hi = pb.getAABB(body, -1, physicsClientId=c)
        assert hi[2] - lo[2] >= 0.3  # the whole length collides (the margin adds a little)
    finally:
        pb.disconnect(c)
    assert len(slabs(_long_hexagonal_prism(0.08), 0.01)) == 8  # short objects as before
