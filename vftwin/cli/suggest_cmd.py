"""`vftwin tasks suggest`: start grasps for a new object's first task (authoring/suggest.py)."""

from __future__ import annotations

from typing import Any

import typer

from vftwin.cli.app import emit_json
from vftwin.cli.app import stdout as out
from vftwin.errors import InfeasibleError


def say(text: str) -> None:
    out.print(text, markup=False, soft_wrap=True)


def _distal(v: Any) -> str:
    return ",".join(f"{float(x):g}" for x in v)


def add_command(obj_name: str, name: str, c: Any, goals: list[str]) -> str:
    """The `vftwin tasks add` line that adds candidate `c` as a task."""
    gl, s = " ".join(f"--goal {g}" for g in goals), c.start
    return (f"vftwin tasks add {obj_name} {name} --left-face {s.left_face} --distal "
            f"'{_distal(s.distal)}' --d-left {s.d_left:g} --d-right {s.d_right:g} --z {s.z:g} "
            f"{gl}")


def run_suggest(cat: Any, obj_name: str, goals: list[str], d: list[float] | None,
                z: list[float] | None, time_limit: float, max_plans: int, top: int,
                hand_name: str, add: str | None, json_out: bool) -> None:
    from vftwin.authoring.suggest import DEFAULT_D, suggest
    from vftwin.model.hand import load_hand

    obj = cat.load(obj_name)
    hand = load_hand(hand_name)
    got = suggest(obj, goals, hand, d_values=tuple(d) if d else DEFAULT_D,
                  z_values=tuple(z) if z else None, time_limit=time_limit,
                  max_plans=max_plans)
    added = None
    if add is not None:
        if not got.feasible:
            raise InfeasibleError(f"no feasible start found for goals {', '.join(goals)} on "
                                  f"{obj_name}: nothing added")
        added = _add(cat, obj_name, add, got.feasible[0], goals, hand_name)
    if json_out:
        doc = got.as_dict()
        doc["feasible"] = doc["feasible"][:top]
        emit_json({"object": obj_name, "goals": goals, **doc, "added": added})
        if not got.feasible:
            raise typer.Exit(3)  # as `plan` exits without a plan
        return
    n = len(got.feasible)
    say(f"{obj_name}, goals {', '.join(goals)}: {n} feasible start(s) of {got.tried} tried "
        f"({got.planned} planned, {got.skipped} past --max-plans)")
    for c in got.feasible[:top]:
        s = c.start
        say(f"  cost {c.cost:g} ({c.steps} steps): faces {s.left_face}-{s.right_face}, distal "
            f"{_distal(s.distal)}, d {s.d_left:g} m, z {s.z:g} m")
    if got.feasible:
        say("add the cheapest: " + add_command(obj_name, "NAME", got.feasible[0], goals))
    for pair, why in got.ruled_out.items():
        say(f"ruled out faces {pair}: {why}")
    if added:
        say(f"added task {added}")
    if not got.feasible:
        raise InfeasibleError(f"no feasible start found for goals {', '.join(goals)} on "
                              f"{obj_name} (tried {got.tried})")


def _add(cat: Any, obj_name: str, name: str, c: Any, goals: list[str], hand_name: str) -> str:
    from vftwin.authoring.edit import add_task
    from vftwin.authoring.store import edit_entry, save_edited

    obj = cat.load(obj_name)
    assert obj.folder is not None
    with edit_entry(obj.folder) as (o, spec):
        save_edited(obj.folder, add_task(o, spec, name, c.start, goals, hand_name))
    return f"{obj_name}/{name}"
