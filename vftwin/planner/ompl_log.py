"""Planner benchmark results in OMPL's benchmark log format, for Planner Arena.

The grammar is the one in OMPL's benchmarking docs ("The benchmark logfile format"): one
experiment, one "planner" per strategy and heuristic, one run per task, and per run `time`
(s, the plan's time_s), `solved`, `status` (an enum: solved, partial, infeasible), `cost`,
`expansions`, `generated` and `task` (the index into the task list in the setup block).
Unavailable values (the cost of an unsolved task) are written as empty fields.
"""

from __future__ import annotations

import platform
from collections.abc import Sequence
from datetime import datetime, timezone
from typing import Any

STATUSES = ("solved", "partial", "infeasible")
RUN_PROPERTIES = (
    ("time", "REAL"),
    ("solved", "BOOLEAN"),
    ("status", "INTEGER"),
    ("cost", "REAL"),
    ("expansions", "INTEGER"),
    ("generated", "INTEGER"),
    ("task", "INTEGER"),
)


def _field(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v) if v == v and abs(v) != float("inf") else ("nan" if v != v else "inf")
    return str(int(v))


def _block(lines: Sequence[str]) -> list[str]:
    return ["<<<|", *(ln.replace("\n", " ") for ln in lines), "|>>>"]


def log_text(
    experiment: str,
    tasks: Sequence[str],
    planners: dict[str, list[dict[str, Any]]],
    *,
    seed: int,
    time_limit: float,
    total_time: float,
    version: str,
    properties: dict[str, int | float] | None = None,
) -> str:
    """The log: `planners` maps a planner name (no whitespace) to its runs, one per task in
    the order of `tasks`, each a dict with status, time_s, cost, expanded, generated."""
    out = [f"vftwin version {version}", f"Experiment {experiment.replace(' ', '_')}"]
    props = properties or {}
    if props:
        out.append(f"{len(props)} experiment properties")
        for k, v in props.items():
            kind = "INTEGER" if isinstance(v, int) else "REAL"
            out.append(f"{k} {kind}={v}")
    out += [
        f"Running on {platform.node() or 'unknown'}",
        f"Starting at {datetime.now(timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ')}",
        *_block([f"task {i} = {t}" for i, t in enumerate(tasks)]),
        *_block([platform.platform(), platform.processor() or "unknown processor"]),
        f"{seed} is the random seed",
        f"{float(time_limit)} seconds per run",
        "4096.0 MB per run",
        f"{len(tasks)} runs per planner",
        f"{float(total_time)} seconds spent to collect the data",
        "1 enum type",
        "status|" + "|".join(STATUSES),
        f"{len(planners)} planners",
    ]
    for name, runs in planners.items():
        out += [name.replace(" ", "_"), "0 common properties"]
        out.append(f"{len(RUN_PROPERTIES)} properties for each run")
        out += [f"{n} {t}" for n, t in RUN_PROPERTIES]
        out.append(f"{len(runs)} runs")
        for i, r in enumerate(runs):
            solved = r["status"] == "solved"
            vals = [
                float(r["time_s"]),
                solved,
                STATUSES.index(r["status"]),
                float(r["cost"]) if solved else None,
                r["expanded"],
                r["generated"],
                r.get("task_index", i),
            ]
            out.append("".join(f"{_field(v)}; " for v in vals))
        out.append(".")
    return "\n".join(out) + "\n"
