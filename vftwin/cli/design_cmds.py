"""`vftwin design sweep|optimize`: hand parameters as study axes (vftwin.design).

Top-level imports stay light (typer and the CLI's own helpers): the planner, the twin, optuna
and matplotlib are imported inside the commands.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import typer

from vftwin.cli import app as cli
from vftwin.cli.option_groups import grouped
from vftwin.errors import InputError

design_app = cli.make_group("Design the hand: sweeps and optimisation over hand-file values.")
cli.app.add_typer(design_app, name="design")

HandOpt = Annotated[str | None, typer.Option(
    "--hand", help="Base hand: a name in vftwin/data/hands or a hand file [default: reference].")]
AxisOpt = Annotated[list[str] | None, typer.Option(
    "--axis", metavar="PATH=SPEC", help="A hand value to vary (repeatable): PATH a dotted path "
    "into the hand file (palm_width, friction.high, physics.pivot_max_skew), SPEC LO:HI:N "
    "(N factors of the base value, e.g. 0.5:1.5:7) or a comma list of values in SI units.")]
ObjectOpt = Annotated[list[str] | None, typer.Option(
    "--object", metavar="NAME", help="Every task of this object (repeatable).")]
TaskOpt = Annotated[list[str] | None, typer.Option(
    "--task", metavar="OBJ/N", help="One task (repeatable).")]
TrialsOpt = Annotated[int | None, typer.Option(
    "--trials", help="Twin trials per solved task; 0 plans only [default: 0].",
    callback=cli.at_least(0))]
NoiseOpt = Annotated[str | None, typer.Option(
    "--noise", help="Noise profile of the twin trials, as in `vftwin validate` "
    "[default: default].")]
NoiseDirOpt = Annotated[list[Path] | None, typer.Option(
    "--noise-dir", help="Folder of your own noise profiles (repeatable).")]
SeedOpt = Annotated[int | None, typer.Option(
    "--seed", help="Campaign seed of every hand's trials [default: 0].",
    callback=cli.at_least(0))]
WorkersOpt = Annotated[int | None, typer.Option(
    "--workers", help="Parallel plans and trials, at least 1 [default: one per core].",
    callback=cli.at_least(1))]
AddressOpt = Annotated[str | None, typer.Option(
    "--address", help="Ray cluster address (--pool ray).")]
ResumeOpt = Annotated[bool, typer.Option(
    "--resume", help="Finish the study in --out: nothing that finished runs again.")]
ArmOpt = Annotated[str | None, typer.Option("--arm", help="Twin arm [default: panda].")]
SearchOpt = Annotated[str | None, typer.Option("--search", help="Planner search.")]
HeuristicOpt = Annotated[str | None, typer.Option("--heuristic", help="Planner heuristic.")]
TimeLimitOpt = Annotated[float | None, typer.Option(
    "--plan-time-limit", help="Planning time limit per task, s [default: 120].",
    callback=cli.at_least(0, above=True))]


def targets(objects: list[str] | None, tasks: list[str] | None,
            catalog_dirs: list[Path] | None) -> list[str] | None:
    """Task ids of --object (every task) and --task, in order, once each; None: none given."""
    if not objects and not tasks:
        return None
    cat = cli.catalog(catalog_dirs)
    out: list[str] = []
    for o in objects or []:
        out += [t for t in cat.task_ids(o) if t not in out]
    for t in tasks or []:
        if "/" not in t:
            raise InputError(f"--task {t!r}: expected OBJECT/TASK (square_prism/1)")
        cat.task(t)  # NotFoundError with a hint
        if t not in out:
            out.append(t)
    return out


@dataclass
class StudyOptions:
    """The options `design sweep` and `design optimize` share: each hand's twin campaign,
    where it runs, and the planner's settings."""

    trials: TrialsOpt = None
    noise: NoiseOpt = None
    noise_dir: NoiseDirOpt = None
    seed: SeedOpt = None
    workers: WorkersOpt = None
    pool: cli.PoolOpt = "local"
    executor: cli.PoolAliasOpt = None
    address: AddressOpt = None
    resume: ResumeOpt = False
    arm: ArmOpt = None
    search: SearchOpt = None
    heuristic: HeuristicOpt = None
    time_limit: TimeLimitOpt = None
    disable_constraint: cli.DisableConstraintOpt = None
    model: cli.ModelOpt = None
    catalog_dirs: cli.CatalogOpt = None
    json_out: cli.JsonOpt = False


def _common(o: StudyOptions, hand: str | None, axis: list[str] | None,
            objects: list[str] | None, task: list[str] | None, out: Path) -> Any:
    from vftwin.campaign.noise import load_profile
    from vftwin.cli.campaign_cmds import _planner_options, check_planner_names, default_workers
    from vftwin.design.sweep import SweepConfig, load_base

    where = cli.chosen_pool(o.pool, o.executor, o.address)
    if o.arm is not None:
        from vftwin.twin.arms import check_arm

        check_arm(o.arm, "--arm")
    check_planner_names(o.search, o.heuristic)
    planner = _planner_options(o.search, o.heuristic, None, o.time_limit, o.disable_constraint,
                               o.model, announce=False)
    resume = o.resume
    base = load_base(hand or "reference") if hand is not None or not resume else None
    if base is not None and axis:
        from vftwin.design.axes import parse_axes

        parse_axes(axis, base)  # a bad axis fails before anything is written
    tasks = targets(objects, task, o.catalog_dirs)
    if tasks is None and not resume:
        raise InputError("give the tasks: --object NAME (every task of it) or --task OBJ/N")
    return SweepConfig(
        out=out, base=base, base_name=hand or ("reference" if not resume else None),
        axes=axis, tasks=tasks, trials=o.trials,
        noise=load_profile(o.noise, o.noise_dir).to_json() if o.noise else None, seed=o.seed,
        arm=o.arm, planner=None if resume and not planner else planner,
        catalog_dirs=[str(d) for d in o.catalog_dirs or []], resume=resume,
        workers=o.workers or default_workers(), pool=where, address=o.address)


def _note(msg: str) -> None:
    cli.stderr.print(msg, markup=False, soft_wrap=True)


@design_app.command("sweep")
@grouped
def sweep_cmd(
    hand: HandOpt = None,
    axis: AxisOpt = None,
    objects: ObjectOpt = None,
    task: TaskOpt = None,
    out: Annotated[Path, typer.Option("--out", help="Sweep folder.")] = Path("sweep"),
    *,
    study: StudyOptions,
) -> None:
    """Plan every task with every hand of a grid over the base hand's values, run a twin
    campaign of each hand's solved plans, and write sweep.json, table.csv, plots/ and
    index.html into --out (docs/design.md)."""
    from vftwin.cli.campaign_cmds import disk_full_is_one_line
    from vftwin.design.sweep import run_sweep

    if axis is None and not study.resume:
        raise InputError("give at least one --axis PATH=SPEC (e.g. palm_width=0.5:1.5:7)")
    cfg = _common(study, hand, axis, objects, task, out)
    json_out = study.json_out
    try:
        with disk_full_is_one_line(out):
            doc = run_sweep(cfg, on_note=_note if not json_out else (lambda s: None))
    except KeyboardInterrupt:
        _note(f"interrupted: what finished is kept in {out}; `vftwin design sweep --out {out} "
              "--resume` runs the rest")
        raise typer.Exit(130) from None
    if json_out:
        cli.emit_json(doc)
        return
    from vftwin.design.report import table_csv
    from vftwin.design.sweep import axes_from_json

    cli.stdout.print(table_csv(doc, axes_from_json(doc["settings"]["axes"])), markup=False,
                     end="")
    cli.stdout.print(f"{len(doc['hands'])} hands in {doc['wall_time_s']:.1f} s; "
                     f"view: {out / 'index.html'}", markup=False)


@design_app.command("optimize")
@grouped
def optimize_cmd(
    hand: HandOpt = None,
    axis: Annotated[list[str] | None, typer.Option(
        "--axis", metavar="PATH=SPEC", help="A hand value the study chooses (repeatable): "
        "PATH=LO:HI (factors of the base value, continuous), or PATH=LO:HI:N / PATH=V1,V2,... "
        "(those values only).")] = None,
    objects: ObjectOpt = None,
    task: TaskOpt = None,
    second: Annotated[str | None, typer.Option(
        "--second", help="Second objective, minimised: change (normalised distance from the "
        "base hand) or cost (mean plan cost of the feasible tasks) [default: change].")] = None,
    n_trials: Annotated[int, typer.Option(
        "--n-trials", help="Hands the study evaluates in all (a resumed study runs the rest).",
        callback=cli.at_least(1))] = 20,
    out: Annotated[Path, typer.Option("--out", help="Study folder.")] = Path("study"),
    *,
    study: StudyOptions,
) -> None:
    """Search the hand values with optuna (multi-objective, SQLite storage in --out): maximise
    the tasks twin-confirmed (feasible with --trials 0), minimise --second; writes
    pareto.md, pareto.png and study.json (docs/design.md)."""
    from vftwin.cli.campaign_cmds import disk_full_is_one_line
    from vftwin.design.optimize import SECONDS, OptimizeConfig, parse_param, run_study

    if axis is None and not study.resume:
        raise InputError("give at least one --axis PATH=SPEC (e.g. palm_width=0.5:1.5)")
    if second is not None and second not in SECONDS:
        raise InputError(f"--second must be one of {', '.join(SECONDS)}, not {second!r}")
    sc = _common(study, hand, None, objects, task, out)
    json_out = study.json_out
    if sc.base is not None:
        for a in axis or []:
            parse_param(a, sc.base)  # a bad axis fails before anything is written
    cfg = OptimizeConfig(out=out, base=sc.base, axes=axis, tasks=sc.tasks, trials=sc.trials,
                         noise=sc.noise, seed=sc.seed, arm=sc.arm, planner=sc.planner,
                         second=second, n_trials=n_trials, catalog_dirs=sc.catalog_dirs,
                         resume=study.resume, workers=sc.workers, pool=sc.pool, address=sc.address)
    try:
        with disk_full_is_one_line(out):
            doc = run_study(cfg, on_note=_note if not json_out else (lambda s: None))
    except KeyboardInterrupt:
        _note(f"interrupted: what finished is kept in {out}; `vftwin design optimize --out "
              f"{out} --resume` continues the study")
        raise typer.Exit(130) from None
    if json_out:
        cli.emit_json(doc)
        return
    from vftwin.design.optimize import pareto_markdown

    cli.stdout.print(pareto_markdown(doc), markup=False, end="")
    cli.stdout.print(f"{len(doc['trials'])} hands evaluated ({doc['ran_trials']} in this run) "
                     f"in {doc['wall_time_s']:.1f} s; {out / 'pareto.md'}", markup=False)
