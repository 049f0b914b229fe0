"""World-level facts the executors rely on."""

from __future__ import annotations

import numpy as np
import pybullet as pb

from tests.twin.handplans import make_plan
from vftwin.model.hand import Hand
from vftwin.model.objects import object_from_spec
from vftwin.twin.executor import Execution, establish_grasp
from vftwin.twin.grasp_frames import Pose
from vftwin.twin.params import TwinParams
from vftwin.twin.plan_check import check_plan
from vftwin.twin.trial import grasp_poses
from vftwin.twin.world import World


def test_switching_a_pad_low_takes_effect_on_a_held_mesh_object() -> None:
    """The curved prism is a convex mesh: Bullet keeps its contact points from step to step
    with the friction they were made with, so switching one body's friction did nothing
    (measured friction/normal 0.6 at "low"). Each pad has a high surface and a low insert and
    the object meets exactly one: the low friction holds from the next step on (the
    dual-surface pad model; the friction model: test_pad_models.py)."""
    plan = make_plan("rectangular_prism_curved", "1", [])
    obj = object_from_spec(plan["object_spec"])
    tp = TwinParams.from_dict(0, plan["hand_spec"], {"pad_model": "dual-surface"})
    rec = check_plan(plan)
    hp, op = grasp_poses(obj, rec.start, Hand.from_spec(plan["hand_spec"]), tp)
    w = World.build(obj, plan["hand_spec"], tp, "floating",
                    Pose(hp.R, hp.t + np.array([0, 0, 0.03])), op, visuals=False)
    try:
        establish_grasp(Execution(w, rec), rec.start, hp)
        w.set_pads("low", "low")
        w.step(10)
        for side in ("left", "right"):
            link = w.pad_low[side]
            pts = pb.getContactPoints(w.object_id, w.hand_id, -1, link, physicsClientId=w.client)
            assert pts, side
            normal = sum(p[9] for p in pts)
            lateral = sum(np.hypot(p[10], p[12]) for p in pts)
            assert lateral <= 1.2 * tp.pad_mu_low * tp.object_mu * normal + 1e-6, side
            assert not pb.getContactPoints(w.object_id, w.hand_id, -1, w.pad[side],
                                           physicsClientId=w.client)
    finally:
        w.close()
