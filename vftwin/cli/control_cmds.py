"""`vftwin next`: the re-planning controller for a robot's driver, one measurement per call;
`vftwin serve`: the same controller as a long-running local HTTP server (control/serve.py)."""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import typer

from vftwin.cli.app import CatalogOpt, JsonOpt, ModelOpt, app, at_least, emit_json, stderr
from vftwin.cli.option_groups import grouped
from vftwin.cli.start_up import imports_at_start_up
from vftwin.control.settings import ControlSettings
from vftwin.errors import InputError
from vftwin.storage import read_json, read_json_text, read_stream_limited

STDIN_WHERE = "measured state on stdin"
DEFAULT = ControlSettings()  # the options' defaults (in the units the options take)
THRESHOLD_MM = round(DEFAULT.position_m * 1e3, 9)
THRESHOLD_DEG = round(math.degrees(DEFAULT.angle_rad), 9)

# The options `next` and `serve` share: what the controller is and how it decides.
TaskArg = Annotated[str | None, typer.Argument(
    help="Catalog task id (square_prism/2); or give --plan.")]
MemoryOpt = Annotated[Path | None, typer.Option(
    "--memory", metavar="FILE", help="The controller's memory between calls (current plan, "
    "steps done, decisions); created on the first call. Without it every call re-plans.")]
PlanOpt = Annotated[Path | None, typer.Option(
    "--plan", metavar="FILE", help="Plan file (vftwin-plan/1): its task, object and hand, "
    "and its steps as the first plan.")]
HandOpt = Annotated[str, typer.Option("--hand", help="Hand name or file (with TASK).")]
ThresholdMmOpt = Annotated[float, typer.Option(
    "--threshold-mm", help="Re-plan when d_left, d_right or z is off the plan by more, mm.",
    callback=at_least(0, above=True))]
ThresholdDegOpt = Annotated[float, typer.Option(
    "--threshold-deg", help="Re-plan when the distal direction is off by more, deg.",
    callback=at_least(0, above=True))]
MaxStepsOpt = Annotated[int, typer.Option(
    "--max-steps", help="Step budget: stop after this many primitives.",
    callback=at_least(0))]
BudgetOpt = Annotated[float, typer.Option(
    "--planning-budget", metavar="S", help="Total re-planning time over the calls of one "
    "--memory, s; once spent, the current plan is followed without re-planning.",
    callback=at_least(0))]


def _read_state(src: str) -> Any:
    """The measured state's JSON from a file or (`-`) stdin, by the one reader of both
    (vftwin/storage.py: the size limit, UTF-8, duplicate keys, NaN literals, nesting)."""
    if src == "-":
        data = read_stream_limited(sys.stdin, "the measured state", STDIN_WHERE)
        return read_json_text(data, "the measured state", STDIN_WHERE)
    return read_json(src, "measured state")


@dataclass
class ControllerOptions:
    """The options `next` and `serve` share: what the controller is and how it decides."""

    plan: PlanOpt = None
    hand: HandOpt = "reference"
    threshold_mm: ThresholdMmOpt = THRESHOLD_MM
    threshold_deg: ThresholdDegOpt = THRESHOLD_DEG
    max_steps: MaxStepsOpt = DEFAULT.max_steps
    planning_budget: BudgetOpt = DEFAULT.planning_budget_s
    catalog_dirs: CatalogOpt = None
    model: ModelOpt = None


def _controller(task: str | None, o: ControllerOptions, context: Any = None) -> Any:
    """The controller of TASK or --plan with the thresholds and budget given (`context`:
    what its plans reuse; None: the process's own)."""
    plan, hand, catalog_dirs = o.plan, o.hand, o.catalog_dirs
    from vftwin.control.controller import Controller, resolutions_for

    if (task is None) == (plan is None):
        raise InputError("give a TASK or --plan (one of them)")
    doc = None
    if plan is not None:
        from vftwin.twin.plan_check import check_plan

        doc = check_plan(read_json(plan, "plan"), str(plan)).model_dump(
            mode="json", by_alias=True, exclude_unset=True)
    from vftwin.planner.settings import RESOLUTION

    res = float((doc or {}).get("resolution") or RESOLUTION)
    settings = ControlSettings(position_m=o.threshold_mm * 1e-3,
                               angle_rad=math.radians(o.threshold_deg), max_steps=o.max_steps,
                               planning_budget_s=o.planning_budget,
                               resolutions=resolutions_for(res), model=o.model)
    if doc is not None:
        return Controller.from_plan(doc, settings, context=context)
    assert task is not None
    return Controller(task, hand, catalog_dirs=[str(d) for d in catalog_dirs or []],
                      settings=settings, context=context)


@app.command("next")
@grouped
@imports_at_start_up("vftwin.control.controller")
def next_step(
    task: TaskArg = None,
    state: Annotated[str, typer.Option(
        "--state", metavar="FILE", help="Measured state, JSON (docs/formats.md, \"Measured "
        "state\"); - reads stdin.")] = "-",
    memory: MemoryOpt = None,
    *,
    controller: ControllerOptions,
    json_out: JsonOpt = True,  # the answer is always one JSON object; accepted like elsewhere
) -> None:
    """Read a measured state, print the next primitive and its command as one JSON object.

    `action` is "step" (execute `step`: primitive, pads, control, targets, and `after`, the
    state it should reach) or "stop" (`reason`: goal reached, no plan and why, budget spent).
    """
    from vftwin.control.controller import memory_lock

    ctl = _controller(task, controller)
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


@app.command("serve")
@grouped
@imports_at_start_up("vftwin.control.controller", "vftwin.control.serve")
def serve(
    task: TaskArg = None,
    host: Annotated[str, typer.Option(
        "--host", help="Address to listen on; the default takes local connections only.")
    ] = "127.0.0.1",
    port: Annotated[int, typer.Option(
        "--port", help="TCP port; 0 picks a free one. The URL is printed on stdout.",
        callback=at_least(0))] = 8754,
    memory: Annotated[Path | None, typer.Option(
        "--memory", metavar="FILE", help="Keep the run's memory in this file (as `next "
        "--memory`, which may take turns with the server); default: in the process.")
    ] = None,
    *,
    controller: ControllerOptions,
) -> None:
    """Serve `next` over HTTP with the controller kept warm: POST /next, POST /reset.

    POST a measured state to /next: the answer is the JSON `vftwin next --memory` prints, the
    run's memory kept by the server; POST /reset starts a new run; GET /health. A bad request
    gets a 4xx and {"error": "..."}, the same line `next` prints. Stops on Ctrl-C or SIGTERM.
    """
    if port > 65535:
        raise InputError(f"--port must be at most 65535, not {port}")
    from vftwin.control.serve import NextService, make_server, serve_until_signal
    from vftwin.planner.reuse import PlanningContext

    ctl = _controller(task, controller, PlanningContext())  # the server's own caches
    try:
        server = make_server(NextService(ctl, memory), host, port)
    except OSError as e:
        raise InputError(f"cannot listen on {host}:{port}: {e.strerror or e}") from None

    def ready(url: str) -> None:
        sys.stdout.write(url + "\n")
        sys.stdout.flush()
        stderr.print(f"vftwin serve: {ctl.task.id} on {url} (POST /next, POST /reset, GET "
                     "/health); Ctrl-C stops", markup=False, soft_wrap=True)

    serve_until_signal(server, ready)
    stderr.print("vftwin serve: stopped", markup=False)
