"""One planning context owns what planning reuses (vftwin/planner/reuse.py): contexts do not
share memory, plans are the same whichever context makes them, and nothing is kept on the
model's own objects."""

from __future__ import annotations

from vftwin.planner import disk_cache, reuse
from vftwin.planner.api import make_problem, plan

TASK = "rectangular_prism_small/2"


def _steps(doc: dict) -> dict:
    return {k: v for k, v in doc.items() if k != "stats"}


def test_contexts_keep_their_caches_apart_and_plan_alike():
    disk_cache.switch_off()  # memory only: what one context holds, the other never sees
    try:
        a, b = reuse.PlanningContext(), reuse.PlanningContext()
        first = plan(TASK, context=a).to_json()
        again = plan(TASK, context=a).to_json()
        other = plan(TASK, context=b).to_json()
        assert {"object", "grasp_space", "heuristic:unfold"} <= set(again["stats"]["reused"])
        assert other["stats"]["reused"] == []  # nothing of a's
        assert _steps(first) == _steps(again) == _steps(other)
        assert not reuse.DEFAULT.spaces.data or all(
            s not in reuse.DEFAULT.spaces.data.values() for s in a.spaces.data.values())
        p = make_problem(TASK, context=b)
        assert p.context is b and p.space is next(iter(b.spaces.data.values()))
    finally:
        disk_cache.switch_off(False)


def test_nothing_is_kept_on_the_objects_and_hands():
    ctx = reuse.PlanningContext()
    p = make_problem(TASK, context=ctx)
    plan(TASK, context=ctx)
    ctx.flush()
    assert not [k for k in p.obj.__dict__ if k.startswith("_vftwin")]
    assert not [k for k in p.hand.__dict__ if k.startswith("_vftwin")]
    fresh = reuse.PlanningContext()  # reads the file the first one wrote
    q = make_problem(TASK, context=fresh)
    assert {"object:disk", "hand:disk", "grasp_space:disk"} <= set(q.reused)
    assert not [k for k in q.obj.__dict__ if k.startswith("_vftwin")]
    assert fresh.object_key(q.obj) == ctx.object_key(p.obj)
    assert fresh.hand_key(q.hand) == ctx.hand_key(p.hand)
