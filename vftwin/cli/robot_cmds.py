"""`vftwin robot import-csv|import-bag` and `vftwin calibrate`: robot trials in, a calibrated
noise profile out (vftwin.robot, docs/robot.md). Heavy imports (rosbags, optuna, the twin) stay
inside the commands."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vftwin.cli.app import app, make_group, stdout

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
        min=0)] = None,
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
