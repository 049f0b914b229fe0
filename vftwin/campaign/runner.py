"""A campaign: plan every task once, run its trials in workers, record, summarise, report."""

from __future__ import annotations

import os
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from vftwin.campaign import jobs
from vftwin.campaign.noise import NoiseProfile, nominal_params, profile_from_json, sample_params
from vftwin.campaign.pool import JobFn, JobResult, LocalPool, Pool
from vftwin.campaign.report import (
    FILES,
    SUMMARY_SCHEMA,
    replay_command,
    trial_outcome,
    write_report,
)
from vftwin.campaign.seeds import trial_seed
from vftwin.campaign.stats import RUNNABLE, TRUST_MAX_FAILURE, summarise
from vftwin.campaign.store import CampaignStore
from vftwin.errors import InputError, PluginError
from vftwin.planner.settings import campaign_planner
from vftwin.storage import atomic_write_json

POOLS = ("local", "ray")  # where trials run: a local process pool or Ray (--executor)


@dataclass(frozen=True)
class Progress:
    total: int  # trials in the campaign
    done: int  # trials recorded, including those found on disk
    failures: int  # dropped so far
    errors: int  # crashed or timed out so far
    message: str = ""


@dataclass
class CampaignConfig:
    """What to run. None for tasks/trials/noise/seed/arm/planner: from DIR on --resume,
    else the defaults (every catalog task, 5 trials, `default` noise, seed 0, panda)."""

    out: Path
    tasks: list[str] | None = None
    trials: int | None = None
    noise: NoiseProfile | None = None
    seed: int | None = None
    arm: str | None = None
    planner: dict[str, Any] | None = None
    catalog_dirs: list[str] = field(default_factory=list)
    resume: bool = False
    workers: int = field(default_factory=lambda: os.cpu_count() or 1)
    pool: str = "local"  # POOLS
    address: str | None = None
    job_timeout_s: float | None = 1800.0
    plans_from: Path | None = None  # another campaign folder whose plans are reused
    loop: str | None = None  # "closed": the re-planning controller runs each trial (vftwin/control)
    trust_max_failure: float = TRUST_MAX_FAILURE  # "trust": the 95 % upper bound below this


def _settings(cfg: CampaignConfig) -> dict[str, Any]:
    """The settings this run asks for (None where it leaves them open)."""
    return {
        "tasks": cfg.tasks,
        "trials": cfg.trials,
        "seed": cfg.seed,
        "noise": cfg.noise.to_json() if cfg.noise else None,
        "arm": cfg.arm,
        "planner": cfg.planner,
        "loop": cfg.loop,
    }


def _defaults(s: dict[str, Any], catalog_dirs: list[str]) -> dict[str, Any]:
    from vftwin.campaign.noise import load_profile
    from vftwin.model.catalog import Catalog

    s = dict(s)
    if s["tasks"] is None:
        s["tasks"] = Catalog(catalog_dirs).task_ids()
    s["trials"] = 5 if s["trials"] is None else s["trials"]
    s["seed"] = 0 if s["seed"] is None else s["seed"]
    s["noise"] = s["noise"] or load_profile("default").to_json()
    s["arm"] = s["arm"] or "panda"
    s["planner"] = campaign_planner(s["planner"])
    s["catalog_dirs"] = catalog_dirs
    s["loop"] = s.get("loop") or "open"
    s["created"] = datetime.now(timezone.utc).isoformat(timespec="seconds")
    s["code"] = code_version()
    return s


def code_version() -> dict[str, Any]:
    """Which code ran the campaign: the same seed gives the same trial only with the same code."""
    import platform
    import subprocess

    info: dict[str, Any] = {"python": platform.python_version()}
    try:
        from importlib.metadata import version

        info["pybullet"] = version("pybullet")
    except Exception:  # not installed as a distribution: nothing to record
        pass
    root = Path(__file__).resolve().parents[2]
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                              text=True, timeout=5)  # fmt: skip
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", "vftwin"],
                               capture_output=True, text=True, timeout=5)  # fmt: skip
        if head.returncode == 0:
            info["git"] = head.stdout.strip()
            info["dirty"] = bool(dirty.stdout.strip())
    except (OSError, subprocess.SubprocessError):
        pass
    return info


def make_pool(kind: str, workers: int, address: str | None, timeout: float | None) -> Any:
    if kind == "local":
        return LocalPool(workers, job_timeout_s=timeout)
    if kind == "ray":
        from vftwin.campaign.ray_pool import RayPool

        return RayPool(workers, address)
    raise InputError(f"unknown pool {kind!r} (known: {', '.join(POOLS)})")


def trial_record(
    task: str, trial: int, seed: int, params: dict, nominal: bool, res: JobResult, noise: str
) -> dict[str, Any]:
    rec: dict[str, Any] = {
        "task": task,
        "object": task.split("/", 1)[0],
        "trial": trial,
        "seed": seed,
        "noise": noise,
        "nominal": nominal,
        "params": params,
    }
    if res.ok and res.value is not None:
        v = res.value
        final = v.get("final") or {}
        rec |= {
            "status": "ok",
            "dropped": bool(v.get("dropped")),
            "overlap": dict(final.get("overlap") or {"left": 0.0, "right": 0.0}),
            "drop_step": v.get("drop_step"),
            "drop_reason": v.get("drop_reason"),
            "executed_steps": v.get("executed_steps"),
            # per-step errors; raw measurements stay out (10x the size; `vftwin simulate` has them)
            "steps": [
                {k: x for k, x in st.items() if k != "measured"} for st in v.get("steps", [])
            ],
            "twin_params": v.get("params"),
            "sim_time_s": v.get("sim_time_s"),
            "wall_time_s": v.get("wall_time_s"),
            "error": None,
        }
        if v.get("control") is not None:
            c = v["control"]
            rec["loop"] = "closed"
            rec["control"] = {k: c.get(k) for k in ("replans", "executed_steps",
                                                    "planning_time_s", "planning_nodes",
                                                    "cost_executed", "stop_reason")}
    else:
        rec |= {"status": "error", "dropped": None, "overlap": None, "steps": [],
                "sim_time_s": None, "wall_time_s": None, "error": res.error}  # fmt: skip
    return rec


_AT = re.compile(r" \(at [^()]*:\d+ in [^()]*\)$")  # where pool.error_line says it was raised


def plugin_error(res: JobResult) -> str | None:
    """The message of a job that failed with a PluginError (a plugin raised, returned a wrong
    result or did not return within the time limit), without where it was raised."""
    prefix = f"{PluginError.__name__}: "
    if res.ok or not res.error or not res.error.startswith(prefix):
        return None
    return _AT.sub("", res.error[len(prefix):])


class Campaign:
    """One run over a campaign folder. `trial_job`/`plan_job` are what the workers call;
    `closed_loop_job` the trial of a closed-loop campaign (`loop: "closed"`, given or resumed):
    the controller's, `vftwin.control.closed_loop.closed_loop_job`, passed in by the caller
    (the CLI, `vftwin.control.campaigns`) because the controller sits above campaigns."""

    def __init__(
        self,
        cfg: CampaignConfig,
        *,
        trial_job: JobFn = jobs.twin_trial,
        plan_job: JobFn = jobs.plan_task,
        closed_loop_job: JobFn | None = None,
        pool: Pool | None = None,
        on_progress: Callable[[Progress], None] | None = None,
    ) -> None:
        self.cfg = cfg
        self.store = CampaignStore(cfg.out)
        self.trial_job, self.plan_job = trial_job, plan_job
        self.closed_loop_job = closed_loop_job
        self._pool = pool
        self.on_progress = on_progress or (lambda p: None)
        self.plans: dict[str, dict[str, Any] | None] = {}

    def run(self) -> dict[str, Any]:
        with self.store.locked():
            return self._run()

    def _run(self) -> dict[str, Any]:
        t0 = time.perf_counter()
        tasks, done, retried = self._prepare()
        self._trial_job()  # a closed-loop campaign without its job: one line, before planning
        atomic_write_json(Path(self.cfg.out) / FILES["noise"], self.settings["noise"])
        ex = self._pool or make_pool(
            self.cfg.pool, self.cfg.workers, self.cfg.address, self.cfg.job_timeout_s
        )
        self.store.open_for_append()
        try:
            self._progress("planning")
            ran = self._execute(ex, tasks, done)
        finally:
            ex.close()
            self.store.close()
        records = [r for r in self.store.records() if r["task"] in tasks]
        for t in tasks:
            self.plans.setdefault(t, self.store.load_plan(t))
        summary = {
            "schema": SUMMARY_SCHEMA,
            "out": str(self.cfg.out),
            "settings": {k: v for k, v in self.settings.items() if k != "schema"},
            "executor": self.cfg.pool if self._pool is None else type(ex).__name__,
            "workers": self.cfg.workers,
            "wall_time_s": time.perf_counter() - t0,
            "ran_trials": ran,
            "resumed_trials": self._found,
            "retried_errors": retried,
            **summarise(self.settings, self.plans, records, self.cfg.trust_max_failure),
            "files": {k: str(Path(self.cfg.out) / v) for k, v in FILES.items()},
        }
        summary["replay"] = self._replays(tasks, records)
        write_report(Path(self.cfg.out), summary, records)
        return summary

    def _replays(self, tasks: list[str], records: list[dict]) -> dict[str, list[dict]]:
        """Per task, every recorded trial with the `vftwin simulate` command that replays it."""
        by_task: dict[str, list[dict]] = {t: [] for t in tasks}
        for r in records:
            by_task.setdefault(r["task"], []).append(r)
        return {
            t: [
                {"trial": r["trial"], "seed": r["seed"], "outcome": trial_outcome(r),
                 "command": replay_command(self.cfg.out, self.store.plan_path(t),
                                           self.settings["arm"], r["seed"],
                                           bool(r.get("nominal")))
                 + (" --closed-loop" if self.settings.get("loop") == "closed" else "")}
                for r in sorted(rs, key=lambda r: r["trial"])
            ]
            for t, rs in by_task.items()
        }

    def _prepare(self) -> tuple[list[str], set[tuple[str, int]], int]:
        """Settings in force, plans to reuse, what is done already; (tasks, done, retried)."""
        req = _settings(self.cfg)
        old = self.store.read_settings() if self.cfg.resume else None
        self.settings = self.store.start(
            req if old else _defaults(req, self.cfg.catalog_dirs), self.cfg.resume
        )
        self.noise = profile_from_json(self.settings["noise"], str(self.store.settings_path))
        tasks: list[str] = self.settings["tasks"]
        if self.cfg.plans_from is not None:
            self._copy_plans(Path(self.cfg.plans_from), tasks)
        retried = self.store.set_aside_errors() if self.cfg.resume else 0
        done = {k for k in self.store.done() if k[0] in tasks}
        records = [r for r in self.store.records() if r["task"] in tasks]
        self._found = len(done)
        self._counts = [len(done), sum(bool(r.get("dropped")) for r in records),
                        sum(r.get("status") != "ok" for r in records)]  # fmt: skip
        self._total = len(tasks) * self.settings["trials"]
        return tasks, done, retried

    def _execute(self, ex: Pool, tasks: list[str], done: set[tuple[str, int]]) -> int:
        """Plan what has no plan, run every missing trial, record each; trials run."""
        pending: dict[str, tuple[str, int, int, dict, bool]] = {}
        for t in tasks:
            plan = self.store.load_plan(t)
            missing = [i for i in range(self.settings["trials"]) if (t, i) not in done]
            if plan is None and missing:
                ex.submit(f"plan:{t}", self.plan_job, self._plan_payload(t))
            else:
                self.plans[t] = plan
                self._submit_trials(ex, t, missing, pending)
        ran = 0
        while ex.outstanding:
            res = ex.wait_one()
            kind, _, key = res.job_id.partition(":")
            if kind == "plan":
                self._on_plan(ex, key, res, done, pending)
                continue
            task, trial, seed, params, nominal = pending.pop(res.job_id)
            rec = trial_record(task, trial, seed, params, nominal, res, self.noise.name)
            self.store.append(rec)
            ran += 1
            self._counts[0] += 1
            self._counts[1] += bool(rec["dropped"])
            self._counts[2] += rec["status"] != "ok"
            self._progress(task)
        return ran

    def _copy_plans(self, src: Path, tasks: list[str]) -> None:
        """Reuse another campaign's plans (same tasks under another noise profile, say)."""
        other = CampaignStore(src)
        if other.read_settings() is None:
            raise InputError("not a campaign folder (no campaign.json)", str(src))
        for t in tasks:
            p = other.load_plan(t)
            if p is not None and self.store.load_plan(t) is None:
                self.store.save_plan(t, p)

    def _plan_payload(self, task: str) -> dict[str, Any]:
        return {
            "task": task,
            "catalog_dirs": self.settings.get("catalog_dirs") or None,
            "planner": self.settings["planner"],
        }

    def _on_plan(self, ex: Pool, task: str, res: JobResult, done: set, pending: dict) -> None:
        plugin_failure = plugin_error(res)
        if plugin_failure is not None:  # a plugin's fault: stop (exit 4), as `vftwin plan` does
            raise PluginError(plugin_failure, f"planning {task}")
        if res.ok and res.value is not None:
            self.store.save_plan(task, res.value)
            self.plans[task] = res.value
        else:
            self.plans[task] = {"status": "error", "error": f"planning failed: {res.error}"}
        missing = [i for i in range(self.settings["trials"]) if (task, i) not in done]
        self._submit_trials(ex, task, missing, pending)

    def _submit_trials(self, ex: Pool, task: str, missing: list[int], pending: dict) -> None:
        plan = self.plans.get(task)
        if plan is None or plan.get("status") not in RUNNABLE:
            # Nothing to execute: the task's trials count as done (none will ever run).
            self._total -= len(missing)
            self._progress(f"{task}: no plan")
            return
        from vftwin.plugins import check_primitives

        # a primitive without a twin executor: stop before any trial (the plan is the
        # document the store holds and the workers get)
        check_primitives([str(s.get("primitive")) for s in plan.get("steps") or []],
                         (plan.get("stats") or {}).get("primitive_sources"))
        for i in missing:
            seed = trial_seed(self.settings["seed"], task, i)
            nominal = self.noise.is_nominal
            params = nominal_params(plan) if nominal else sample_params(self.noise, seed, plan)
            job_id = f"trial:{task}#{i}"
            pending[job_id] = (task, i, seed, params, nominal)
            payload = {"plan": plan, "arm": self.settings["arm"], "seed": seed,
                       "params": None if nominal else params}  # fmt: skip
            ex.submit(job_id, self._trial_job(), payload)

    def _trial_job(self) -> JobFn:
        """The closed-loop trial when the campaign's loop is closed and no job was injected."""
        if self.settings.get("loop") == "closed" and self.trial_job is jobs.twin_trial:
            if self.closed_loop_job is None:
                raise InputError("this campaign is closed loop: run it with `vftwin campaign "
                                 "--closed-loop` (from Python: closed_loop_job="
                                 "vftwin.control.closed_loop.closed_loop_job)")
            return self.closed_loop_job
        return self.trial_job

    def _progress(self, message: str) -> None:
        done, failures, errors = self._counts
        self.on_progress(Progress(self._total, done, failures, errors, message))


def run_campaign(cfg: CampaignConfig, **kwargs: Any) -> dict[str, Any]:
    return Campaign(cfg, **kwargs).run()
