"""`plan TASK_ID`."""


from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from vftwin.cli.app import (
    MODEL_DOC,
    CatalogOpt,
    DisableConstraintOpt,
    JsonOpt,
    ModelOpt,
    app,
    at_least,
    emit_json,
    known_task,
    output_file,
    stderr,
    stdout,
    text_table,
)
from vftwin.errors import NotFoundError
from vftwin.planner import disk_cache
from vftwin.planner.api import DEFAULT_TASK, plan
from vftwin.planner.settings import DEFAULTS, PlannerSettings
from vftwin.storage import atomic_write_json
from vftwin.units import check_offset

if TYPE_CHECKING:
    from vftwin.schemas.plan import PlanFile


def plan_summary(plan: "PlanFile") -> dict[str, Any]:
    """What `vftwin plan --json` prints of a plan."""
    from vftwin.schemas.plan import Totals

    tot = plan.totals or Totals()
    return {
        "task": plan.task,
        "status": plan.status,
        "message": plan.message,
        "cost": tot.cost,
        "actions": [s.primitive for s in plan.steps],
        "stats": plan.stats,
        "final": {
            "overlap": tot.overlap.by_side() if tot.overlap else None,
            "goal_reached": tot.goal_reached,
        },
        "strategy": plan.strategy,
        "heuristic": plan.heuristic,
        "model": plan.model,
        "predicted_success": tot.predicted_success,
    }


@app.command("plan")
def plan_cmd(
    task_id: Annotated[str, typer.Argument(help="OBJECT/TASK, e.g. square_prism/1")] = DEFAULT_TASK,
    search: Annotated[
        str, typer.Option("--search", help="astar | weighted-astar | greedy | dijkstra | a plugin")
    ] = DEFAULTS.strategy,
    heuristic: Annotated[
        str, typer.Option("--heuristic", help="unfold | paper | zero | a plugin")
    ] = DEFAULTS.heuristic,
    weight: Annotated[
        float | None, typer.Option(
            "--weight", help="w of weighted-astar (f = g + w h), > 0; default: the heuristic's "
            "recommended weight (100 for weighted-astar + paper, said on stderr), else 1",
            show_default=False, callback=at_least(0, above=True))
    ] = DEFAULTS.weight,
    resolution: Annotated[
        float, typer.Option("--resolution", help=f"slide/move step, m ({MODEL_DOC})",
                            callback=at_least(0, above=True))
    ] = DEFAULTS.resolution,
    time_limit: Annotated[
        float | None, typer.Option("--time-limit", help="seconds; past it, the best partial plan",
                                   show_default="none", callback=at_least(0, above=True))
    ] = None,
    node_budget: Annotated[
        int, typer.Option("--node-budget", help="max expansions; past it, the best partial plan",
                          callback=at_least(1))
    ] = DEFAULTS.node_budget,
    disable_constraint: DisableConstraintOpt = None,
    hand: Annotated[
        str, typer.Option("--hand", help="hand name (vftwin/data/hands: reference, "
                          "reference-uncalibrated) or hand file; the plan carries it to the twin")
    ] = DEFAULTS.hand,
    model: ModelOpt = None,
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="write the plan file here")
    ] = None,
    catalog_dirs: CatalogOpt = None,
    as_json: JsonOpt = False,
    risk: Annotated[
        float, typer.Option("--risk", help="lambda of the risk cost lambda * -log p_success "
                            "per step (the hand's success model, vftwin/risk); 0: the paper's "
                            "costs", callback=at_least(0))
    ] = DEFAULTS.risk,
    no_cache: Annotated[
        bool, typer.Option("--no-cache", help="neither read nor write the planner's disk cache "
                           "(also VFTWIN_CACHE=off)")
    ] = False,
) -> None:
    """Plan a task: the cheapest sequence of primitives moving both contacts into goal regions.

    The model (hand, d, z, primitives, costs, goal test, limits): docs/model.md. Exit 3 when
    the task has no plan; a plan file written with -o then says so (status infeasible) and
    `vftwin simulate` refuses it with exit 3.
    """
    disk_cache.switch_off(no_cache)
    check_offset(resolution, "--resolution", limit=0.05)  # 5 -> "did you mean 5 mm?"
    output_file(output, "-o", "plan.json")
    settings = PlannerSettings(
        strategy=search, heuristic=heuristic, weight=weight, resolution=resolution,
        time_limit=time_limit, node_budget=node_budget,
        disabled_constraints=tuple(disable_constraint or ()), hand=hand,
        model=model or DEFAULTS.model, risk=risk,
    )
    note = settings.recommendation()
    if note:
        stderr.line(note)
    try:
        doc = plan(task_id, catalog_dirs=catalog_dirs, **settings.options())
    except NotFoundError:
        # the commands' catalog names the nearest thing for the usual slips (an object's
        # name alone, a mistyped object); asked only then: it validates the object's file
        # again, where the planner reads its cached model
        known_task(task_id, catalog_dirs)
        raise
    for why in doc.stats.get("heuristic_assumptions_unmet", []):
        stderr.line(f"warning: {doc.heuristic} may not be admissible here: {why}")
    if output is not None:
        atomic_write_json(output, doc.to_json())
    summary = plan_summary(doc)
    if as_json:
        if output is not None:
            summary["plan_file"] = str(output)
        emit_json(summary)
    elif doc.status == "infeasible":  # one line on stderr: what stopped it (explain.py)
        stderr.line(f"error: {doc.task}: {doc.message}")
        if output is not None:
            stderr.line(f"plan written to {output}")
    else:
        print_plan(doc)
        if output is not None:
            stderr.line(f"plan written to {output}")
    if doc.status != "solved":
        raise typer.Exit(3)


def print_plan(doc: "PlanFile") -> None:
    """The plan's summary line and its steps' table on stdout (plain text: no rich)."""
    from vftwin.schemas.plan import Totals

    st, tot = doc.stats, doc.totals or Totals()
    stdout.line(
        f"{doc.task}: {doc.status}, cost {tot.cost:g}, "
        f"{len(doc.steps)} steps ({doc.strategy} + {doc.heuristic}; "
        f"{st['expanded']} expanded, {st['generated']} generated, {st['time_s'] * 1e3:.1f} ms)"
    )
    if doc.message:
        stdout.line(doc.message)
    rows = []
    for s in doc.steps:
        a, ov = s.after.state, s.after.overlap
        ctl = [k for k, v in s.control.by_side().items() if v == "position"]
        rows.append((
            str(s.index + 1),
            s.primitive,
            f"{s.pads.left}/{s.pads.right}",
            "+".join(ctl),
            f"{a.d_left:.4f}",
            f"{a.d_right:.4f}",
            f"{a.z:.4f}",
            f"{a.left_face}/{a.right_face}",
            "-" if ov is None else f"{ov.left:.2f}/{ov.right:.2f}",
            "-" if s.predicted_success is None else f"{s.predicted_success:.3f}",
        ))
    stdout.line(text_table(("#", "primitive", "pads L/R", "pos. ctl", "d_left m", "d_right m",
                            "z m", "faces", "overlap", "p success"), rows))
    if tot.overlap is not None:
        stdout.line(f"predicted final overlap: left {tot.overlap.left:.3f}, "
                    f"right {tot.overlap.right:.3f}")
    if tot.predicted_success is not None:
        stdout.line(f"predicted success: {tot.predicted_success:.3f} "
                    f"(risk lambda {tot.risk:g})")
