"""`vftwin robot import-csv|import-bag` and `vftwin calibrate`: robot trials in, a calibrated
noise profile out (vftwin.robot, docs/robot.md). Heavy imports (rosbags, optuna, the twin) stay
inside the commands."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vftwin.cli.app import (
    PoolAliasOpt,
    PoolOpt,
    app,
    at_least,
    chosen_pool,
    make_group,
    stderr,
    stdout,
)
from vftwin.schemas.noise_parameters import fit_names

robot_app = make_group("Robot trial records (vftwin-robot-trials/1): import a lab's results.")
app.add_typer(robot_app, name="robot")

OutOpt = Annotated[Path, typer.Option("--out", "-o", help="The robot trials file to write "
                                      "(JSON Lines); written whole or not at all.")]


@robot_app.command("import-csv")
def import_csv_cmd(
    csv_file: Annotated[Path, typer.Argument(metavar="FILE", help="The lab's sheet: a header "
                                             "line (task, outcome, plan, trial, drop_step, "
                                             "overlap_left, overlap_right, notes), one trial a "
                                             "row.")],
    out: OutOpt,
) -> None:
    """Read a lab's trial sheet (CSV) and write it as robot trial records."""
    from vftwin.robot.csv_import import import_csv
    from vftwin.robot.records import write_records

    recs = import_csv(csv_file)
    n = write_records(out, recs)
    stdout.print(f"{n} trials -> {out}", markup=False)


@robot_app.command("import-bag")
def import_bag_cmd(
    bags: Annotated[list[Path], typer.Argument(metavar="BAG...", help="ROS 2 bag folders "
                                               "(MCAP or SQLite), one trial each.")],
    task: Annotated[str, typer.Option("--task", help="The task the trials ran (object/N).")],
    out: OutOpt,
    plan: Annotated[Path | None, typer.Option("--plan", help="The plan file that ran "
                                              "(hashed into the record).")] = None,
    outcome: Annotated[str | None, typer.Option(
        "--outcome", help="completed, dropped or aborted, if the bag has no /vftwin/outcome "
        "message.")] = None,
    drop_step: Annotated[int | None, typer.Option(
        "--drop-step", help="dropped: the step it dropped at (1 = first, 0 = grasping).",
        callback=at_least(0))] = None,
    topic: Annotated[str, typer.Option("--topic", help="The measured-state topic "
                                       "(std_msgs/String, one MeasuredState JSON a step).")]
    = "/vftwin/measured_state",
) -> None:
    """Read per-step measured states from ROS 2 bags and write them as robot trial records."""
    from vftwin.robot.bag_import import import_bag
    from vftwin.robot.records import write_records

    recs = [import_bag(b, task, plan=plan, outcome=outcome, drop_step=drop_step,
                       measured_topic=topic) for b in bags]
    n = write_records(out, recs)
    steps = sum(len(r.steps or []) for r in recs)
    stdout.print(f"{n} trials, {steps} measured steps -> {out}", markup=False)


@app.command(context_settings={"allow_extra_args": True})
def calibrate(
    ctx: typer.Context,
    robot_trials: Annotated[str, typer.Argument(
        metavar="ROBOT_TRIALS", help="A robot trials file (vftwin-robot-trials/1) or a shipped "
        "dataset's name (paper).")],
    params: Annotated[list[str], typer.Option(
        "--params", metavar="P [P ...]", help=f"Parameters to fit: {fit_names()}; "
        "docs/robot.md.")],
    budget: Annotated[int, typer.Option(
        "--budget", help="Study trials (each one twin campaign of the dataset's plans).",
        callback=at_least(1))] = 20,
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder: study.db (resumable: the "
                                      "same command continues it), profile.json, fit.json, "
                                      "report.md.")] = Path("calibration"),
    plans: Annotated[Path | None, typer.Option(
        "--plans", help="Folder of the plans the robot ran, OBJECT__N.json (`python "
        "tools/paper_plans.py DIR` writes the authors' plans).")] = None,
    base: Annotated[str, typer.Option("--base", help="The noise profile the fitted values go "
                                      "into (name or file).")] = "default",
    trials_per_plan: Annotated[int, typer.Option(
        "--trials-per-plan", help="Twin trials of each plan per study trial (below 4 a "
        "plan's twin rate is too loose to pin a drop rate: a warning).",
        callback=at_least(1))] = 4,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the twin trials and of the "
                                      "search.", callback=at_least(0))] = 0,
    arm: Annotated[str, typer.Option("--arm", help="Arm driver of the twin trials.")] = "panda",
    workers: Annotated[int | None, typer.Option(
        "--workers", help="Parallel twin trials [default: one per core].",
        callback=at_least(1))] = None,
    loo_budget: Annotated[int, typer.Option(
        "--loo-budget", help="Leave one object out, refitted: study trials of each object's "
        "own study on the other objects (0: no refit).", callback=at_least(0))] = 0,
    loo_trials_per_plan: Annotated[int | None, typer.Option(
        "--loo-trials-per-plan", help="Twin trials of each held-out plan under its refit "
        "[default: --trials-per-plan].", callback=at_least(1))] = None,
    pool: PoolOpt = "local",
    executor: PoolAliasOpt = None,
) -> None:
    """Fit the noise profile's physical parameters to robot trials (optuna, SQLite storage)."""
    import os

    from vftwin.campaign.noise import load_profile
    from vftwin.errors import InputError
    from vftwin.robot.calibrate import Setup
    from vftwin.robot.calibrate import calibrate as run_calibration
    from vftwin.robot.params import check_params
    from vftwin.robot.records import resolve_dataset
    from vftwin.twin.arms import check_arm

    extra = list(ctx.args)
    if any(a.startswith("-") for a in extra):
        raise InputError(f"unknown option {next(a for a in extra if a.startswith('-'))!r}")
    names = [n for p in [*params, *extra] for n in p.split(",") if n]
    check_params(names)
    pool = chosen_pool(pool, executor)
    check_arm(arm, "--arm")
    from vftwin.robot.calibrate import MIN_TRIALS_PER_PLAN

    for opt, n in (("--trials-per-plan", trials_per_plan),
                   ("--loo-trials-per-plan", loo_trials_per_plan)):
        if n is not None and n < MIN_TRIALS_PER_PLAN:
            stderr.print(f"warning: {opt} {n}: with fewer than {MIN_TRIALS_PER_PLAN} twin "
                         "trials a plan, a plan the twin never dropped still fits a robot "
                         "drop rate of ~25 % (Beta(0.5, n + 0.5)): the likelihood is flat in "
                         "the drop mechanisms", markup=False)
    setup = Setup(records_path=resolve_dataset(robot_trials), params=names, out=out,
                  budget=budget, plans_dir=plans, base=load_profile(base),
                  trials_per_plan=trials_per_plan, seed=seed, arm=arm,
                  workers=workers or os.cpu_count() or 1, pool=pool,
                  loo_budget=loo_budget, loo_trials_per_plan=loo_trials_per_plan,
                  on_trial=lambda t: stderr.print(
                      (f"[{t['study']}] " if t.get("study") else "")
                      + f"study trial {t['done']}/{t['budget']}: "
                      + ", ".join(f"{k} {v:.4g}" for k, v in t["values"].items())
                      + f"; log-likelihood {t['loglik']:.2f}", markup=False))
    fit = run_calibration(setup)
    from vftwin.view.calibration import write_html

    html_file = write_html(out / "report.html", fit, fit["meta"])
    for p, v in fit["params"].items():
        stdout.print(f"{p}: {v['value']:.4g} {v['unit']} (95 % {v['ci95'][0]:.4g}-"
                     f"{v['ci95'][1]:.4g})", markup=False)
    stdout.print(f"leave one object out ({'refitted' if fit['loo_refit'] else 'selected'}):"
                 " robot inside the 95 % predictive interval for "
                 f"{fit['loo_inside']} of {len(fit['loo'])} objects", markup=False)
    stdout.print(f"profile: {fit['files']['profile']}  report: {fit['files']['report']}, "
                 f"{html_file}", markup=False)
