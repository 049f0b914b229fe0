"""Edits that keep work: carry regions and tasks over to a replaced shape; what a removal loses.

`objects new NAME --force` replaces an object's shape. Its regions and tasks are carried over
when they still fit the new shape (a region still lies on a face of that id, a task's start
grasp still passes the geometric and the planner's checks and its goals were all kept); what
does not fit is listed, and the replacement is refused unless the caller allows the loss.
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass, field
from typing import Any

from vftwin.errors import VftwinError
from vftwin.model.objects import ObjectModel, StartGrasp, object_from_spec


@dataclass
class Carried:
    """The new spec with what could be kept, and what could not (name -> reason)."""

    spec: dict[str, Any]
    kept_regions: list[str] = field(default_factory=list)
    kept_tasks: list[str] = field(default_factory=list)
    lost_regions: dict[str, str] = field(default_factory=dict)
    lost_tasks: dict[str, str] = field(default_factory=dict)

    @property
    def loses(self) -> bool:
        return bool(self.lost_regions or self.lost_tasks)

    def lost_text(self) -> str:
        """One line's worth: 'region(s) a (why), task(s) b (why)'."""
        parts = []
        if self.lost_regions:
            parts.append("region(s) " + ", ".join(f"{n} ({why})"
                                                  for n, why in self.lost_regions.items()))
        if self.lost_tasks:
            parts.append("task(s) " + ", ".join(f"{n} ({why})"
                                                for n, why in self.lost_tasks.items()))
        return "; ".join(parts)


def _model(spec: dict[str, Any]) -> ObjectModel:
    return object_from_spec(json.loads(json.dumps(spec)))


def carry_over(old: dict[str, Any], new: dict[str, Any], hand_name: str = "reference") -> Carried:
    """Copy of `new` with the regions and tasks of `old` that still fit the new shape."""
    from vftwin.authoring.contact import check_start_geometry
    from vftwin.authoring.edit import add_region, planner_check

    out = Carried(copy.deepcopy(new))
    model = _model(out.spec)
    for name, reg in (old.get("regions") or {}).items():
        try:
            out.spec = add_region(model, out.spec, name, str(reg["face"]),
                                  [list(p) for p in reg["polygon"]], replace=True)
            out.kept_regions.append(name)
        except (VftwinError, KeyError, TypeError, ValueError) as e:
            out.lost_regions[name] = _short(e).removeprefix(f"region {name}: ")
    model = _model(out.spec)
    same_faces = old.get("faces") == new.get("faces")
    for name, task in (old.get("tasks") or {}).items():
        missing = [g for g in task.get("goals", []) if g not in out.spec.get("regions", {})]
        if missing:
            out.lost_tasks[name] = f"goal region(s) {', '.join(missing)} lost"
            continue
        try:
            s = task["start"]
            start = StartGrasp(str(s["left_face"]), str(s["right_face"]),
                               tuple(float(x) for x in s["distal"]),  # type: ignore[arg-type]
                               float(s["d_left"]), float(s["d_right"]), float(s.get("z", 0.0)))
            check_start_geometry(model, start, hand_name)
            planner_check(model, start, hand_name)
        except (VftwinError, KeyError, TypeError, ValueError) as e:
            out.lost_tasks[name] = _short(e)
            continue
        kept = copy.deepcopy(task)
        if not same_faces:
            kept.pop("reference", None)  # a result on the old shape says nothing of the new
        out.spec.setdefault("tasks", {})[name] = kept
        out.kept_tasks.append(name)
    _model(out.spec)  # what is written loads
    return out


def _short(e: BaseException) -> str:
    text = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
    return text if len(text) <= 120 else text[:117] + "..."


def content_summary(spec: dict[str, Any]) -> str:
    """'3 region(s) (a, b, c) and 1 task(s) (t)' or '' when the object has neither."""
    regions = list(spec.get("regions") or {})
    tasks = list(spec.get("tasks") or {})
    parts = []
    if regions:
        parts.append(f"{len(regions)} region(s) ({', '.join(regions)})")
    if tasks:
        parts.append(f"{len(tasks)} task(s) ({', '.join(tasks)})")
    return " and ".join(parts)
