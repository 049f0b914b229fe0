"""`vftwin validate`: twin validation campaigns (vftwin.campaign), parse -> run -> print."""

from __future__ import annotations

import errno
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from vftwin.campaign.gate import FAIL_ON_LEVELS, GATE_FAILED_EXIT
from vftwin.campaign.stats import TRUST_MAX_FAILURE, trials_for_trust
from vftwin.cli.app import (
    ARM_HELP,
    CatalogOpt,
    ClosedLoopOpt,
    DisableConstraintOpt,
    JsonOpt,
    ModelOpt,
    PoolAliasOpt,
    PoolOpt,
    app,
    at_least,
    catalog,
    chosen_pool,
    emit_json,
    stderr,
    stdout,
)
from vftwin.errors import InputError
from vftwin.planner.settings import CAMPAIGN_TIME_LIMIT, DEFAULTS, PlannerSettings
from vftwin.units import check_fraction

CompareLoopsOpt = Annotated[bool, typer.Option(
    "--compare-loops", help="Run open loop (DIR/open) and closed loop (DIR/closed) on the "
    "same trial seeds and plans; DIR/compare.md puts them side by side.")]


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def resolve_targets(names: list[str], catalog_dirs: list[Path] | None) -> list[str] | None:
    """Task ids for TASK_ID or OBJECT arguments, in order, once each; None for none given."""
    if not names:
        return None
    cat = catalog(catalog_dirs)
    out: list[str] = []
    for n in names:
        if "/" in n:
            cat.task(n)  # raises NotFoundError with a hint
            ids = [n]
        else:
            ids = cat.task_ids(n)
        out += [t for t in ids if t not in out]
    return out


@contextmanager
def progress_bar(enabled: bool) -> Iterator[Callable[[Any], None]]:
    """A callback drawing trials done, failures so far and time left on stderr.

    The bar appears with the first report, so an error in the arguments shows alone.
    """
    bar: Progress | None = None
    tid: Any = None

    def update(p: Any) -> None:
        nonlocal bar, tid
        if not enabled:
            return
        if bar is None:
            bar = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn(
                    "trials · {task.fields[failures]} dropped · {task.fields[errors]} errors"
                ),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=stderr.real(),
            )
            bar.start()
            tid = bar.add_task("validate", total=p.total, completed=p.done,
                               failures=p.failures, errors=p.errors)  # fmt: skip
        bar.update(tid, total=p.total, completed=p.done, failures=p.failures, errors=p.errors)

    try:
        yield update
    finally:
        if bar is not None:
            bar.stop()


SHORT = {"Planning time (s)": "Plan (s)", "Execution time (s)": "Exec (s)",
         "Overlap left": "Overlap L", "Overlap right": "Overlap R"}  # fmt: skip


DISK_FULL = (errno.ENOSPC, errno.EDQUOT)  # no space left, quota exceeded


@contextmanager
def disk_full_is_one_line(out: Path) -> Iterator[None]:
    """A full disk while the campaign writes (trials.jsonl, summary, report): one line and
    exit 1, not a traceback. What was recorded stays (whole lines), so --resume continues."""
    try:
        yield
    except OSError as e:
        if e.errno not in DISK_FULL:
            raise
        where = e.filename or f"in {out}"
        stderr.print(f"error: disk full writing {where}; free space and rerun with --resume",
                     markup=False, soft_wrap=True)
        raise typer.Exit(1) from None


def set_aside_invalid_lines(out: Path) -> None:
    """--resume: lines of trials.jsonl that are no valid record of the campaign (not JSON,
    wrong types, a trial number past --trials, a task it does not have) go to rejected.jsonl
    with a warning each; they are not counted and their trials run again."""
    from vftwin.campaign.store import CampaignStore

    store = CampaignStore(out)
    if store.read_settings() is None or not store.has_trials():
        return
    with store.locked():
        notes = store.set_aside_invalid()
    for note in notes:
        stderr.print(f"warning: {note}", markup=False, soft_wrap=True)


def _table(title: str, columns: tuple[str, ...], rows: list[list[str]], left: set[str]) -> Table:
    t = Table(title=title, title_justify="left")
    for c in columns:
        t.add_column(SHORT.get(c, c), justify="left" if c in left else "right", no_wrap=True)
    for r in rows:
        t.add_row(*r)
    return t


def summary_table(summary: dict[str, Any]) -> Table:
    from vftwin.campaign.report import OBJECT_COLUMNS, object_cells

    rows = [object_cells(r) for r in summary["objects"]]
    rows.append(object_cells(summary["all"], "All objects"))
    return _table("Per object (the paper's Table I)", OBJECT_COLUMNS, rows, {"Object"})


def task_table(summary: dict[str, Any]) -> Table:
    from vftwin.campaign.report import TASK_COLUMNS, task_cells

    rows = [task_cells(r) for r in summary["tasks"]]
    return _table("Per task", TASK_COLUMNS, rows, {"Task", "Plan", "Verdict"})


@app.command()
def validate(
    targets: Annotated[
        list[str] | None,
        typer.Argument(help="Task ids (square_prism/1) or object names; default: every task."),
    ] = None,
    trials: Annotated[
        int | None, typer.Option("--trials", help="Trials per task, at least 1 [default: 5].",
                                 callback=at_least(1))
    ] = None,
    noise: Annotated[
        str | None,
        typer.Option(
            "--noise",
            help="Noise profile: a name (nominal, default, stress, friction, or one in "
            "--noise-dir) or a profile file [default: default].",
        ),
    ] = None,
    noise_dir: Annotated[
        list[Path] | None,
        typer.Option("--noise-dir", help="Folder of your own noise profiles (repeatable)."),
    ] = None,
    seed: Annotated[
        int | None,
        typer.Option("--seed", help="Campaign seed, at least 0; trial seeds derive from it "
                     "[default: 0].", callback=at_least(0)),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option("--workers", help="Parallel trials, at least 1 [default: one per core].",
                     callback=at_least(1)),
    ] = None,
    pool: PoolOpt = "local",
    executor: PoolAliasOpt = None,
    address: Annotated[
        str | None,
        typer.Option("--address", help="Ray cluster address (--pool ray); default: local."),
    ] = None,
    out: Annotated[
        Path, typer.Option("--out", help="Campaign folder: trials.jsonl, report.md, plots.")
    ] = Path("campaign"),
    resume: Annotated[
        bool,
        typer.Option(
            "--resume", help="Finish the campaign in --out: run only the trials missing or crashed."
        ),
    ] = False,
    arm: Annotated[
        str | None, typer.Option(
            "--arm", help=ARM_HELP + " [default: panda].")
    ] = None,
    search: Annotated[
        str | None, typer.Option("--search", help="Planner search: astar, weighted-astar, "
                                 "greedy, dijkstra or a plugin "
                                 f"[default: {DEFAULTS.strategy}].")
    ] = None,
    strategy: Annotated[  # the old name of --search, kept for scripts
        str | None, typer.Option("--strategy", hidden=True)
    ] = None,
    heuristic: Annotated[
        str | None, typer.Option("--heuristic", help="Planner heuristic "
                                 f"[default: {DEFAULTS.heuristic}].")
    ] = None,
    weight: Annotated[
        float | None, typer.Option("--weight", help="Planner weight w, > 0 [default: the "
                                   "heuristic's recommended weight, else 1].",
                                   callback=at_least(0, above=True))
    ] = None,
    time_limit: Annotated[
        float | None,
        typer.Option("--plan-time-limit", help="Planning time limit per task, s "
                     f"[default: {CAMPAIGN_TIME_LIMIT:g}].",
                     callback=at_least(0, above=True)),
    ] = None,
    timeout: Annotated[
        float,
        typer.Option("--trial-timeout", help="Kill a job (plan or trial) after this many s.",
                     callback=at_least(0, above=True)),
    ] = 1800.0,
    plans_from: Annotated[
        Path | None,
        typer.Option("--plans-from", help="Reuse the plans of another campaign folder."),
    ] = None,
    disable_constraint: DisableConstraintOpt = None,
    model: ModelOpt = None,
    hand: Annotated[
        str | None, typer.Option("--hand", help="Hand: a name in vftwin/data/hands or a hand "
                                 "file; the plans and the twin follow it [default: reference].")
    ] = None,
    fail_on: Annotated[
        str | None,
        typer.Option("--fail-on", metavar="LEVEL", help=f"Exit {GATE_FAILED_EXIT} if any task's "
                     "verdict is LEVEL or worse: check (anything but trust fails) or avoid "
                     "(only avoid, untested and no plan fail) [default: always exit 0]."),
    ] = None,
    trust_max_failure: Annotated[float | None, typer.Option(
        "--trust-max-failure", help="A task is trust only if its failure rate's 95 % Wilson "
        "upper bound is below this fraction (so one trial is never trust) [default: "
        f"{TRUST_MAX_FAILURE:g}: {trials_for_trust()} drop-free trials].")] = None,
    closed_loop: ClosedLoopOpt = False,
    compare_loops: CompareLoopsOpt = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Run N randomised twin trials of each task's plan and report which plans to trust.

    The report (DIR/report.md) prints beside every trial the `vftwin simulate` command that
    replays it exactly. Verdicts: trust < check < avoid (report.md says how they are decided).
    """
    from vftwin.campaign import CampaignConfig, load_profile, run_campaign
    from vftwin.campaign.gate import campaign_gate
    from vftwin.twin.arms import check_arm

    if resume:
        check_resumable(out, compare_loops)
    if strategy is not None:
        if search is not None and search != strategy:
            raise InputError("--strategy is the old name of --search: give only --search")
        stderr.print("note: --strategy is now --search", markup=False)
        search = strategy
    if fail_on is not None and fail_on not in FAIL_ON_LEVELS:
        raise InputError(f"--fail-on must be one of {', '.join(FAIL_ON_LEVELS)}, not {fail_on!r}")
    check_planner_names(search, heuristic)
    check_fraction(trust_max_failure, "--trust-max-failure")
    if plans_from is not None and not (plans_from / "campaign.json").is_file():
        raise InputError("--plans-from: not a campaign folder (no campaign.json)", str(plans_from))
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} is a file: a campaign is a folder (trials.jsonl, "
                         "report.md, ...): give another --out")
    pool = chosen_pool(pool, executor, address)
    if arm is not None:
        check_arm(arm, "--arm")
    if pool == "ray":
        from vftwin.campaign.ray_pool import import_ray

        import_ray()  # fail before planning anything
    planner = _planner_options(search, heuristic, weight, time_limit, disable_constraint, model,
                               announce=not resume)
    if hand is not None:
        planner["hand"] = _hand_option(hand)
    cfg = CampaignConfig(
        out=out,
        tasks=resolve_targets(targets or [], catalog_dirs),
        trials=trials,
        noise=load_profile(noise, noise_dir) if noise else None,
        seed=seed,
        arm=arm,
        planner=planner or None,
        catalog_dirs=[str(d) for d in catalog_dirs or []],
        resume=resume,
        workers=workers or default_workers(),
        pool=pool,
        address=address,
        job_timeout_s=timeout,
        plans_from=plans_from,
        trust_max_failure=TRUST_MAX_FAILURE if trust_max_failure is None else trust_max_failure,
    )
    if closed_loop and compare_loops:
        raise InputError("give --closed-loop or --compare-loops, not both")
    if compare_loops:
        from vftwin.control.campaigns import compare_campaigns

        with resume_hint_on_interrupt(out, " --compare-loops"), disk_full_is_one_line(out), \
                progress_bar(not json_out) as on_progress:
            doc = compare_campaigns(cfg, on_progress=on_progress)
        if json_out:
            emit_json(doc)
        else:
            stdout.print(doc["markdown"], markup=False, soft_wrap=True)
            stdout.print(f"report: {doc['files']['comparison']}", markup=False)
        return
    cfg.loop = "closed" if closed_loop else None
    with resume_hint_on_interrupt(out), disk_full_is_one_line(out):
        if resume:
            set_aside_invalid_lines(out)
        with progress_bar(not json_out) as on_progress:
            summary = run_campaign(cfg, on_progress=on_progress,
                                   closed_loop_job=_closed_loop_job())
    for t in summary.get("tasks", []):  # said where a script sees it, not only in tables
        if t.get("verdict") == "no plan":
            why = t.get("plan_error") or t.get("plan_status")
            stderr.print(f"warning: no plan for {t['task']} ({why}): none of its trials ran; "
                         f"`vftwin plan {t['task']}` says why (--fail-on avoid exits 5 on it)",
                         markup=False, soft_wrap=True)
    gate = campaign_gate(summary, fail_on) if fail_on else None
    if gate is not None:
        summary["gate"] = gate
    if json_out:
        emit_json(summary)
        _exit_on_gate(gate)
        return
    # piped to a file: wide enough for the tables, not squeezed into 80 columns
    out_console = stdout if stdout.is_terminal else Console(highlight=False, width=170)
    out_console.print(summary_table(summary))
    out_console.print(task_table(summary))
    out_console.print(
        f"{summary['ran_trials']} trials run in {summary['wall_time_s']:.1f} s; "
        f"report: {summary['files']['report']}",
        markup=False,
    )
    if gate is not None:
        failing = "; ".join(f"{f['task']} ({f.get('basis') or f['verdict']})"
                            for f in gate["failing"])
        out_console.print(f"gate --fail-on {fail_on}: "
                          + (f"FAILED: {failing}" if failing else "PASSED"), markup=False)
    _exit_on_gate(gate)


INTERRUPTED_EXIT = 130  # 128 + SIGINT, as a shell reports Ctrl-C


def _closed_loop_job() -> Any:
    """The controller's trial job, for a campaign that is (or, resumed, was) closed loop."""
    from vftwin.control.closed_loop import closed_loop_job

    return closed_loop_job


def check_resumable(out: Path, compare_loops: bool = False) -> None:
    """--resume needs a campaign to finish: a missing folder or one without campaign.json
    is an error, not a new campaign started silently."""
    from vftwin.campaign.store import SETTINGS_FILE

    if not out.is_dir():
        raise InputError(f"--resume: {out} does not exist; run without --resume to start a "
                         "campaign there")
    roots = [out / "open", out / "closed"] if compare_loops else [out]
    if not any((r / SETTINGS_FILE).is_file() for r in roots):
        raise InputError(f"--resume: {out} holds no campaign (no {SETTINGS_FILE}); run without "
                         "--resume to start one")


@contextmanager
def resume_hint_on_interrupt(out: Path, extra: str = "") -> Iterator[None]:
    """Ctrl-C: one line saying how to finish the campaign, exit 130 (the finished trials are
    on disk, whole lines)."""
    try:
        yield
    except KeyboardInterrupt:
        stderr.print(f"interrupted: the finished trials are kept in {out}; "
                     f"`vftwin validate --out {out} --resume{extra}` runs the rest", markup=False,
                     soft_wrap=True)
        raise typer.Exit(INTERRUPTED_EXIT) from None


def _exit_on_gate(gate: dict[str, Any] | None) -> None:
    if gate is not None and not gate["passed"]:
        raise typer.Exit(GATE_FAILED_EXIT)


def _planner_options(search: str | None, heuristic: str | None, weight: float | None,
                     time_limit: float | None, disable_constraint: list[str] | None,
                     model: str | None, announce: bool) -> dict[str, Any]:
    """The planner options given (a campaign's defaults fill the rest: planner/settings.py);
    a recommended weight is announced, unknown constraints fail before anything runs."""
    given = {"strategy": search, "heuristic": heuristic, "weight": weight,
             "time_limit": time_limit,
             "disabled_constraints": sorted(set(disable_constraint)) if disable_constraint
             else None, "model": model}
    if model is not None:
        from vftwin.model.rules import load_model

        load_model(model)  # an unknown model fails before anything runs
    if weight is None and announce:
        note = PlannerSettings(strategy=search or DEFAULTS.strategy,
                               heuristic=heuristic or DEFAULTS.heuristic).recommendation()
        if note:
            stderr.print(note, markup=False, soft_wrap=True)
    if disable_constraint:
        from vftwin.plugins import registry

        for name in disable_constraint:
            registry().get("constraint", name)  # an unknown name fails before anything runs
    return {k: v for k, v in given.items() if v is not None}


def _hand_option(hand: str) -> str:
    """--hand as the campaign stores it: a shipped hand's name, or a hand file's absolute
    path (its workers and a resumed run find it wherever they start); a missing or invalid
    hand file fails here in one line, before anything is planned."""
    from vftwin.errors import VftwinError
    from vftwin.model.hand import load_hand

    try:
        load_hand(hand)
    except VftwinError as e:
        raise type(e)(f"--hand: {e}") from None
    p = Path(hand)
    return hand if not p.suffix and len(p.parts) == 1 else str(p.resolve())


def check_planner_names(search: str | None, heuristic: str | None) -> None:
    """Unknown --search/--heuristic fail here, before anything is planned (exit 2)."""
    from vftwin.plugins import registry

    reg = registry()
    for kind, opt, name in (("strategy", "--search", search), ("heuristic", "--heuristic",
                                                                  heuristic)):
        if name is not None and name not in reg.names(kind):
            raise InputError(f"{opt} {name!r} is not known (known: {', '.join(reg.names(kind))})")
