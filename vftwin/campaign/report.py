"""DIR/report.md, DIR/summary.json and the figures, from a campaign summary."""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import Any

from vftwin.campaign import plots
from vftwin.campaign.stats import (
    AVOID_FAILURE_RATE,
    AVOID_MEAN_OVERLAP,
    TRUST_MAX_FAILURE,
    TRUST_MIN_OVERLAP,
    trials_for_trust,
)
from vftwin.storage import atomic_write_json, atomic_write_text

SUMMARY_SCHEMA = "vftwin-campaign-summary/1"
VIEW_FILE = "view.html"  # written by `vftwin view DIR`
FILES = {
    "trials": "trials.jsonl",
    "summary": "summary.json",
    "report": "report.md",
    "overlap_plot": "overlap.png",
    "failure_plot": "failure_rate.png",
    "task_failure_plot": "failure_rate_tasks.png",
    "noise": "noise.json",  # the campaign's noise profile, for replaying a trial
}
OBJECT_COLUMNS = (
    "Object", "Tasks", "Trials", "Planning time (s)", "Execution time (s)", "Failure rate",
    "95 % CI", "Overlap left", "Overlap right", "Errors",
)  # fmt: skip
TASK_COLUMNS = (
    "Task", "Plan", "Steps", "Planning time (s)", "Execution time (s)", "Failure rate",
    "95 % CI", "Overlap left", "Overlap right", "Predicted L/R", "Success pred./held",
    "Errors", "Verdict",
)  # fmt: skip


def replay_command(out: Path | str, plan_file: Path | str, arm: str, seed: int,
                   nominal: bool) -> str:
    """The `vftwin simulate` command that reruns one campaign trial exactly: same plan, arm,
    seed and (from the same profile and seed) the same sampled physical parameters."""
    cmd = ["vftwin", "simulate", str(plan_file), "--arm", arm, "--seed", str(seed)]
    if not nominal:
        cmd += ["--noise", str(Path(out) / FILES["noise"])]
    return shlex.join(cmd)


def trial_outcome(r: dict[str, Any]) -> str:
    if r.get("status") != "ok":
        return "error"
    if r.get("dropped"):
        step = r.get("drop_step")
        return "dropped " + ("in the grasp" if step is None or step < 0 else f"at step {step + 1}")
    ov = r.get("overlap") or {}
    return f"held, overlap {ov.get('left', 0):.2f}/{ov.get('right', 0):.2f}"


def _num(x: float | None, fmt: str = "{:.1f}") -> str:
    return "–" if x is None else fmt.format(x)


def _rate(s: dict[str, Any]) -> str:
    if s["failure_rate"] is None:
        return "–"
    return f"{100 * s['failure_rate']:.0f} % ({s['failures']}/{s['completed']})"


def _success(row: dict[str, Any]) -> str:
    """The plan's predicted success (vftwin/risk) and the share of its trials held."""
    pred, rate = row.get("predicted_success"), row.get("failure_rate")
    held = "–" if rate is None else f"{1 - rate:.2f}"
    return f"{_num(pred, '{:.2f}')} / {held}"


def _ci(s: dict[str, Any]) -> str:
    if not s["failure_ci95"]:
        return "–"
    lo, hi = s["failure_ci95"]
    return f"{100 * lo:.0f}–{100 * hi:.0f} %"


def _ov(o: dict[str, Any]) -> str:
    if o["mean"] is None:
        return "–"
    return f"{100 * o['mean']:.0f} ± {100 * o['std']:.0f} %"


def _pred(p: dict[str, Any]) -> str:
    if p["left"] is None:
        return "–"
    return f"{100 * p['left']:.0f}/{100 * p['right']:.0f} %"


def _trial_cells(row: dict[str, Any]) -> list[str]:
    """The columns an object's row and a task's share: times, success rate, overlaps."""
    return [_num(row["planning_time_s"], "{:.2f}"), _num(row["execution_time_s"]), _rate(row),
            _ci(row), _ov(row["overlap"]["left"]), _ov(row["overlap"]["right"])]


def object_cells(row: dict[str, Any], name: str | None = None) -> list[str]:
    return [name or row["object"], str(row["tasks"]), str(row["trials"]), *_trial_cells(row),
            str(row["errors"])]


def task_cells(row: dict[str, Any]) -> list[str]:
    return [row["task"], row["plan_status"], _num(row["plan_steps"], "{:d}"),
            *_trial_cells(row), _pred(row["predicted_overlap"]), _success(row),
            str(row["errors"]), row["verdict"]]


def _code(c: dict[str, Any]) -> str:
    out = f"Python {c.get('python', '?')}, pybullet {c.get('pybullet', '?')}"
    if c.get("git"):
        out = f"git {c['git'][:10]}{' with local changes' if c.get('dirty') else ''}, " + out
    return out


def _md_table(header: tuple[str, ...], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _trust_max(summary: dict[str, Any]) -> float:
    return float((summary.get("verdict_rule") or {}).get("trust_max_failure",
                                                          TRUST_MAX_FAILURE))


def markdown(summary: dict[str, Any]) -> str:
    st = summary["settings"]
    noise = st["noise"]
    rows = [object_cells(r) for r in summary["objects"]]
    rows.append(object_cells(summary["all"], "**All objects**"))
    out = [
        "# Twin validation campaign",
        "",
        f"{len(st['tasks'])} tasks × {st['trials']} trials, noise profile `{noise['name']}`, "
        f"campaign seed {st['seed']}, arm `{st['arm']}`, executor `{summary['executor']}` "
        f"with {summary['workers']} workers; this run took {summary['wall_time_s']:.0f} s "
        f"({summary['ran_trials']} trials run, {summary['resumed_trials']} found on disk).",
        "",
        f"Noise: {noise.get('description') or '(no description)'}",
        "",
        *(["Closed loop: every trial re-planned from the measured state after each primitive "
           "(vftwin/control); its steps are the controller's, not the plan's.", ""]
          if st.get("loop") == "closed" else []),
        f"Code: {_code(st.get('code') or {})}",
        "",
        f"Interactive view: `vftwin view DIR` writes [{VIEW_FILE}]({VIEW_FILE}) in this folder "
        "(per task its verdict and failure rate, linked to its plan step by step).",
        "",
        "## Per object (the paper's Table I)",
        "",
        "Planning time: mean over the object's plans. Execution time: simulated seconds per "
        "trial. Failure: the object was dropped; the rate is over the trials that ran to the "
        "end, with a Wilson 95 % interval. Overlap: contact area inside the goal region over "
        "contact area, mean ± standard deviation over the trials that kept the object. "
        "Errors: trials whose worker crashed or timed out (not counted as failures).",
        "",
        _md_table(OBJECT_COLUMNS, rows),
        "",
        "![goal region overlap per object and finger](overlap.png)",
        "",
        "![failure rate per object](failure_rate.png)",
        "",
        "## Per task",
        "",
        f"Verdict: **trust** = no drop, no error, every trial ends with at least "
        f"{100 * TRUST_MIN_OVERLAP:.0f} % of each finger's contact in its goal, and the "
        f"failure rate's 95 % upper bound is below {100 * _trust_max(summary):.0f} % "
        "(`--trust-max-failure`; with no drop that takes "
        f"{trials_for_trust(_trust_max(summary))} trials); "
        f"**avoid** = failure rate at least {100 * AVOID_FAILURE_RATE:.0f} %, or a finger "
        f"whose mean overlap is below {100 * AVOID_MEAN_OVERLAP:.0f} %; **check** = anything "
        "between. Predicted: the overlap the planner expected.",
        "",
        _md_table(TASK_COLUMNS, [task_cells(r) for r in summary["tasks"]]),
        "",
        "![failure rate per task](failure_rate_tasks.png)",
        "",
    ]
    replay = [r for r in summary["tasks"] if r["dropped_seeds"]]
    if replay:
        out += ["## Dropped trials (seeds to replay)", ""]
        out += [f"- `{r['task']}`: {', '.join(map(str, r['dropped_seeds']))}" for r in replay]
        out.append("")
    trials = [(task, t) for task, ts in (summary.get("replay") or {}).items() for t in ts]
    if trials:
        out += ["## Every trial and the command that replays it", "",
                "Each command reruns that trial exactly (same plan, arm, seed and sampled "
                "physical parameters); add `--gui` to watch it or `--gif FILE` to record it.",
                ""]
        out.append(_md_table(("Task", "Trial", "Seed", "Outcome", "Replay"), [
            [task, str(t["trial"]), str(t["seed"]), t["outcome"], f"`{t['command']}`"]
            for task, t in trials]))
        out.append("")
    errs = [r for r in summary["tasks"] if r["error_messages"] or r["plan_error"]]
    if errs:
        out += ["## Errors", ""]
        for r in errs:
            for m in ([r["plan_error"]] if r["plan_error"] else []) + r["error_messages"]:
                out.append(f"- `{r['task']}`: {m}")
        out.append("")
    return "\n".join(out)


def write_report(out: Path, summary: dict[str, Any], records: list[dict]) -> None:
    objects = [r["object"] for r in summary["objects"]]
    plots.overlap_plot(records, objects, out / FILES["overlap_plot"])
    plots.failure_plot(
        summary["objects"], "object", out / FILES["failure_plot"], "Failure rate per object"
    )
    plots.failure_plot(
        summary["tasks"], "task", out / FILES["task_failure_plot"], "Failure rate per task"
    )
    atomic_write_text(out / FILES["report"], markdown(summary))
    atomic_write_json(out / FILES["summary"], summary)
