"""`vftwin simulate` and `vftwin demo`: run plans through the PyBullet twin."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from vftwin.campaign.gate import DEFAULT_TOLERANCE, GATE_FAILED_EXIT
from vftwin.cli import app as cli
from vftwin.errors import InfeasibleError, InputError
from vftwin.planner.settings import DEFAULTS
from vftwin.storage import atomic_write_json, read_json

ToleranceOpt = Annotated[float, typer.Option(
    "--tolerance", help="--gate: overlap (a fraction, 0-1) the twin may fall short of the "
    "prediction.")]
ArmOpt = Annotated[str, typer.Option("--arm", help=cli.ARM_HELP + ".")]
SeedOpt = Annotated[int, typer.Option(
    "--seed", help="Seed of the trial's random draws (and of --noise), at least 0.",
    callback=cli.at_least(0))]


def check_display() -> None:
    """--gui needs a window: on Linux without DISPLAY or WAYLAND_DISPLAY, one clean error
    (PyBullet would print its own lines on stdout and exit 1)."""
    import os
    import sys

    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        raise InputError("--gui needs a display, and this machine has none (DISPLAY is not "
                         "set): use --gif FILE.gif, or `vftwin view` on the trial")


def _warn_if_stale(doc: dict[str, Any], path: Path) -> None:
    """The catalog's object changed since the plan was made: say what, on stderr (the twin
    runs the copy the plan carries, which is what was planned)."""
    from vftwin.model.identity import catalog_changes

    changes = catalog_changes(doc)
    if changes:
        cli.stderr.print(f"warning: {path}: the catalog's object {doc['object']!r} has changed "
                         f"since this plan was made ({', '.join(changes)}); simulating the plan's "
                         f"own copy of it. Plan again for the current object: vftwin plan "
                         f"{doc.get('task')} -o {path}", markup=False, soft_wrap=True)


def _load_plan(path: Path) -> Any:
    """The plan file validated in full (a PlanFile record), before the twin starts."""
    from vftwin.twin.plan_check import check_plan

    doc = read_json(path, "plan")
    plan = check_plan(doc, str(path))
    _warn_if_stale(doc, path)
    if plan.status == "infeasible" or not plan.steps:
        # `plan -o` records an infeasible search too; there is nothing to execute in it.
        raise InfeasibleError(f"the plan is {plan.status!r} with {len(plan.steps)} "
                              "steps: nothing to simulate", str(path))
    from vftwin.plugins import check_executors

    # every primitive has a twin executor, before PyBullet starts
    check_executors(plan)
    return plan


def _progress(quiet: bool) -> Any:
    """Step i of n on stderr, numbered like the plan table: 1..n, the start grasp is 0."""

    def report(i: int, n: int, what: str) -> None:
        cli.stderr.print(f"step {i}/{n} {what}", markup=False)

    return report


def summary_lines(res: dict[str, Any]) -> list[str]:
    fin = res["final"]
    pred = fin.get("predicted_overlap") or {}
    lines = [
        f"task {res['task']} on {res['arm']}: "
        + (f"DROPPED {_drop_where(res['drop_step'])} ({res['drop_reason']})" if res["dropped"]
           else f"{res['executed_steps']}/{res['n_steps']} steps, no drop"),
        f"final overlap measured left {fin['overlap']['left']:.3f} right "
        f"{fin['overlap']['right']:.3f}; predicted left {pred.get('left', 0):.3f} right "
        f"{pred.get('right', 0):.3f}",
        f"sim {res['sim_time_s']:.2f} s in {res['wall_time_s']:.2f} s wall "
        f"({res['sim_time_s'] / max(res['wall_time_s'], 1e-9):.1f}x real time)",
    ]
    from vftwin.twin.placement import SETUP_EVENT

    lines += [e for e in res.get("events", []) if e.startswith(SETUP_EVENT)]
    reach = res.get("arm_reach")
    if reach is not None and not reach["in_reach"]:
        lines.append(f"ARM OUT OF REACH: a hand target was missed by up to "
                     f"{reach['max_error_mm']:.1f} mm / {reach['max_error_deg']:.1f} deg")
    return lines


def _drop_where(step: int | None) -> str:
    """Step numbers as in the plan table (1..n); the file's drop_step is 0-based, -1 = grasp."""
    return "during the start grasp" if step is None or step < 0 else f"at step {step + 1}"


def _table(res: dict[str, Any]) -> None:
    from rich.table import Table

    t = Table("#", "primitive", "faces", "centroid mm", "rotation deg", "IoU")
    for s in res["steps"]:
        c = s["centroid_error_mm"]
        t.add_row(str(s["index"] + 1), s["primitive"], "ok" if s["face_match"] else "MISMATCH",
                  "-" if c is None else f"{c:.2f}", f"{s['rotation_error_deg']:.2f}",
                  f"{s['iou']:.3f}")
    cli.stdout.print(t)


NoiseOpt = Annotated[str | None, typer.Option(
    "--noise", metavar="PROFILE",
    help="Draw the trial's physical parameters from this noise profile with --seed, as a "
    "campaign does (a name: nominal, default, stress, friction, or a profile file). "
    "[default: none, the nominal world]")]


@cli.app.command()
def simulate(
    plan_file: Annotated[Path, typer.Argument(help="Plan file (vftwin-plan/1).")],
    arm: ArmOpt = "panda",
    seed: SeedOpt = 0,
    noise: NoiseOpt = None,
    noise_dir: Annotated[list[Path] | None, typer.Option(
        "--noise-dir", metavar="DIR", help="Folder of your own noise profiles (repeatable).")
    ] = None,
    gui: Annotated[bool, typer.Option("--gui", help="Open the PyBullet window.")] = False,
    gif: Annotated[Path | None, typer.Option("--gif", help="Write a GIF of the run.")] = None,
    gate: Annotated[bool, typer.Option(
        "--gate", help=f"Exit {GATE_FAILED_EXIT} unless the plan passed: no drop, every step run, "
        "each finger's final overlap at most --tolerance below the prediction.")] = False,
    tolerance: ToleranceOpt = DEFAULT_TOLERANCE,
    closed_loop: cli.ClosedLoopOpt = False,
    json_out: cli.JsonOpt = False,
) -> None:
    """Execute a plan in the PyBullet twin; report predicted vs measured contact per step.

    Exit 0 when it ran (a drop is reported, not an error) unless --gate is given: then exit
    5 when the plan did not pass. A campaign's report prints, beside each trial, the command
    that replays it exactly (--noise CAMPAIGN/noise.json --seed S); add --gui or --gif.
    """
    from vftwin.units import check_fraction

    check_fraction(tolerance, "--tolerance", allow_zero=True)
    if gif is not None and gif.suffix.lower() != ".gif":
        raise InputError(f"--gif {gif}: the animation is written as GIF: name it *.gif, not "
                         f"{gif.suffix or 'a file without a suffix'!r}")
    cli.output_file(gif, "--gif", "execution.gif")
    if noise_dir and noise is None:  # it would be ignored: the run would be nominal
        raise InputError("--noise-dir names where --noise PROFILE is looked up: give --noise "
                         "too (without it the run is nominal)")
    if gui:
        check_display()
    plan = _load_plan(plan_file)
    params = None
    if noise is not None:
        from vftwin.campaign.noise import load_profile, sample_params

        profile = load_profile(noise, noise_dir)
        if not profile.is_nominal:
            params = sample_params(profile, seed, plan.to_json())
    from vftwin.campaign.gate import trial_gate
    from vftwin.twin.render import Recorder
    from vftwin.twin.trial import run_trial

    rec = None
    if gif:  # a closed loop re-plans: the plan's predictions are not its steps' targets
        from vftwin.twin.render import plan_snapshots

        rec = Recorder(gif_path=gif, goals=list(plan.goals),
                       predicted=[] if closed_loop else plan_snapshots(plan))
    run: Any = run_trial
    if closed_loop:
        from vftwin.control.closed_loop import run_closed_loop_trial as run
    res = run(plan, arm=arm, seed=seed, params=params, gui=gui,
              progress=rec.chain(_progress(json_out)) if rec else _progress(json_out),
              recorder=rec)
    verdict = trial_gate(res, tolerance) if gate else None
    if json_out:
        cli.emit_json({**res, "gate": verdict} if verdict is not None else res)
    else:
        _table(res)
        for line in summary_lines(res):
            cli.stdout.print(line, markup=False)
        if res.get("control"):
            from vftwin.control.report import control_line

            cli.stdout.print(control_line(res["control"]), markup=False)
        if gif:
            cli.stdout.print(f"GIF: {gif}", markup=False)
        if verdict is not None:
            cli.stdout.print("gate: " + ("PASSED" if verdict["passed"] else
                                         "FAILED: " + "; ".join(verdict["reasons"])), markup=False)
    if verdict is not None and not verdict["passed"]:
        raise typer.Exit(GATE_FAILED_EXIT)


@cli.app.command()
def demo(
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("demo"),
    task: Annotated[str, typer.Option("--task", help="Task id to plan.")] = "square_prism/1",
    arm: ArmOpt = "panda",
    catalog_dirs: cli.CatalogOpt = None,
    time_limit: Annotated[float, typer.Option(
        "--time-limit", help="Planner time limit, s.",
        callback=cli.at_least(0, above=True))] = 120.0,
    disable_constraint: cli.DisableConstraintOpt = None,
    model: cli.ModelOpt = None,
    json_out: cli.JsonOpt = False,
) -> None:
    """Plan a task, simulate it, write plan.json, trial.json, execution.gif, final.png and
    view.html (the interactive view of the trial)."""
    from vftwin.planner.api import plan as make_plan
    from vftwin.twin.render import Recorder
    from vftwin.twin.trial import run_trial

    out = out.resolve()
    if not json_out:
        cli.stderr.print(f"planning {task} ...", markup=False)
    plan = make_plan(task, catalog_dirs=catalog_dirs, time_limit=time_limit,
                     disabled_constraints=tuple(disable_constraint or ()),
                     model=model or DEFAULTS.model)
    doc = plan.to_json()
    atomic_write_json(out / "plan.json", doc)
    if plan.status == "infeasible" or not plan.steps:
        raise InfeasibleError(f"the planner found no plan for {task}: "
                              f"{plan.message or plan.status}")
    from vftwin.plugins import check_executors

    check_executors(plan)
    from vftwin.twin.render import plan_snapshots

    rec = Recorder(gif_path=out / "execution.gif", png_path=out / "final.png",
                   goals=list(plan.goals), predicted=plan_snapshots(plan))
    res = run_trial(plan, arm=arm, progress=rec.chain(_progress(json_out)), recorder=rec)
    atomic_write_json(out / "trial.json", res)
    from vftwin.view import build

    build.write_view(out / "view.html", "trial", *build.trial_page(res, doc))
    files = {k: str(out / f) for k, f in (("plan", "plan.json"), ("trial", "trial.json"),
                                          ("gif", "execution.gif"), ("png", "final.png"),
                                          ("view", "view.html"))}
    if json_out:
        cli.emit_json({"output": str(out), "files": files, "dropped": res["dropped"],
                   "final": {"overlap": res["final"]["overlap"],
                             "predicted_overlap": res["final"]["predicted_overlap"]},
                   "sim_time_s": res["sim_time_s"], "wall_time_s": res["wall_time_s"]})
        return
    cli.stdout.print(f"plan: {len(plan.steps)} steps "
                     f"({', '.join(s.primitive for s in plan.steps)})", markup=False)
    for line in summary_lines(res):
        cli.stdout.print(line, markup=False)
    cli.stdout.print(f"wrote {out}/: plan.json trial.json execution.gif final.png view.html",
                     markup=False)
