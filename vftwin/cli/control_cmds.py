"""`vftwin next`: the re-planning controller for a robot's driver, one measurement per call."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from vftwin.cli.app import CatalogOpt, JsonOpt, ModelOpt, app, at_least, emit_json
from vftwin.errors import InputError
from vftwin.storage import read_json, read_json_text, read_stream_limited

STDIN_WHERE = "measured state on stdin"


def _read_state(src: str) -> Any:
    """The measured state's JSON from a file or (`-`) stdin, by the one reader of both
    (vftwin/storage.py: the size limit, UTF-8, duplicate keys, NaN literals, nesting)."""
    if src == "-":
        data = read_stream_limited(sys.stdin, "the measured state", STDIN_WHERE)
        return read_json_text(data, "the measured state", STDIN_WHERE)
    return read_json(src, "measured state")


@app.command("next")
def next_step(
    task: Annotated[str | None, typer.Argument(
        help="Catalog task id (square_prism/2); or give --plan.")] = None,
    state: Annotated[str, typer.Option(
        "--state", metavar="FILE", help="Measured state, JSON (docs/formats.md, \"Measured "
        "state\"); - reads stdin.")] = "-",
    memory: Annotated[Path | None, typer.Option(
        "--memory", metavar="FILE", help="The controller's memory between calls (current plan, "
        "steps done, decisions); created on the first call. Without it every call re-plans.")
    ] = None,
    plan: Annotated[Path | None, typer.Option(
        "--plan", metavar="FILE", help="Plan file (vftwin-plan/1): its task, object and hand, "
        "and its steps as the first plan.")] = None,
    hand: Annotated[str, typer.Option("--hand", help="Hand name or file (with TASK).")
                    ] = "reference",
    threshold_mm: Annotated[float, typer.Option(
        "--threshold-mm", help="Re-plan when d_left, d_right or z is off the plan by more, mm.",
        callback=at_least(0, above=True))] = 2.5,
    threshold_deg: Annotated[float, typer.Option(
        "--threshold-deg", help="Re-plan when the distal direction is off by more, deg.",
        callback=at_least(0, above=True))] = 2.0,
    max_steps: Annotated[int, typer.Option(
        "--max-steps", help="Step budget: stop after this many primitives.",
        callback=at_least(0))] = 60,
    planning_budget: Annotated[float, typer.Option(
        "--planning-budget", metavar="S", help="Total re-planning time over the calls of one "
        "--memory, s; once spent, the current plan is followed without re-planning.",
        callback=at_least(0))] = 20.0,
    catalog_dirs: CatalogOpt = None,
    model: ModelOpt = None,
    json_out: JsonOpt = True,  # the answer is always one JSON object; accepted like elsewhere
) -> None:
    """Read a measured state, print the next primitive and its command as one JSON object.

    `action` is "step" (execute `step`: primitive, pads, control, targets, and `after`, the
    state it should reach) or "stop" (`reason`: goal reached, no plan and why, budget spent).
    """
    from vftwin.control.controller import (
        Controller,
        ControlSettings,
        memory_lock,
        resolutions_for,
    )

    if (task is None) == (plan is None):
        raise InputError("give a TASK or --plan (one of them)")
    doc = None
    if plan is not None:
        from vftwin.storage import read_json
        from vftwin.twin.plan_check import check_plan

        doc = check_plan(read_json(plan, "plan"), str(plan)).model_dump(
            mode="json", by_alias=True, exclude_unset=True)
    res = float((doc or {}).get("resolution") or 0.005)
    settings = ControlSettings(position_m=threshold_mm * 1e-3,
                               angle_rad=math.radians(threshold_deg), max_steps=max_steps,
                               planning_budget_s=planning_budget,
                               resolutions=resolutions_for(res), model=model)
    if doc is not None:
        ctl = Controller.from_plan(doc, settings)
    else:
        assert task is not None
        ctl = Controller(task, hand, catalog_dirs=[str(d) for d in catalog_dirs or []],
                         settings=settings)
    measured = _read_state(state)  # before the lock: a slow driver's pipe holds no one up
    if memory is None:
        decision = ctl.next(measured)
    else:
        with memory_lock(memory):  # load -> decide -> save as one update of the file
            if memory.exists():
                ctl.load_memory(memory)
            decision = ctl.next(measured)
            ctl.save_memory(memory)
    emit_json(decision.to_json())
