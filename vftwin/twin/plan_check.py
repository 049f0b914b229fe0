"""The plan check, run once before any simulation (and before PyBullet is imported).

The whole plan is validated against the plan schema (vftwin.schemas.plan: every step's
command and snapshot typed, unknown keys refused), then what a schema cannot say: the
object and hand specs build a valid model, the goals and the faces the steps name exist, and
the start grasp is one the hand can hold (vftwin/model/start_checks.py).
"""

from __future__ import annotations

from typing import Any

from vftwin.errors import InputError
from vftwin.schemas.plan import PLAN_SCHEMA, PlanFile  # noqa: F401 (PLAN_SCHEMA re-exported)
from vftwin.schemas.validate import parse


def check_plan(plan: Any, where: str | None = None) -> PlanFile:
    """The validated plan record; InputError naming `where`, the field and what was expected."""
    from vftwin.model.hand import hand_from_record
    from vftwin.model.objects import object_from_record
    from vftwin.model.start_checks import check_plan_start

    rec = parse(PlanFile, plan, where)
    src = f"{where}: " if where else ""
    # the specs validated with the plan: the models from their records (no second parse)
    obj = object_from_record(rec.object_spec, plan["object_spec"], None, f"{src}object_spec")
    hand = hand_from_record(rec.hand_spec, plan["hand_spec"])
    if rec.object != obj.name:
        raise InputError(f"expected the object_spec's name {obj.name!r}, got {rec.object!r}",
                         f"{src}object")
    for i, g in enumerate(rec.goals):
        if g not in obj.regions:
            raise InputError(f"goal region {g!r} is not a region of {obj.name}",
                             f"{src}goals.{i}")
    snaps = [("start", rec.start)] + [(f"steps.{i}.after", s.after)
                                      for i, s in enumerate(rec.steps)]
    for path, snap in snaps:
        for k in ("left_face", "right_face"):
            fid = getattr(snap.state, k)
            if fid not in obj.faces:
                raise InputError(f"face {fid!r} is not a face of {obj.name}",
                                 f"{src}{path}.state.{k}")
    # the start grasp held to the rules of every start (vftwin/model/start_checks.py)
    st = rec.start.state
    check_plan_start(obj, hand, st.left_face, st.right_face, st.distal,
                     {"left": st.d_left, "right": st.d_right}, st.z, f"{src}start.state")
    for i, step in enumerate(rec.steps):
        if step.index != i:
            raise InputError(f"expected step index {i}, got {step.index}", f"{src}steps.{i}.index")
    return rec
