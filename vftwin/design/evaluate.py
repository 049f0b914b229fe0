"""Evaluate hands: plan every target task with each hand, then run a twin campaign of the
solved plans, one campaign folder per hand (vftwin.campaign: store, runner, pools).

A hand's folder holds its hand file (hand.json), its campaign (campaign/: plans/ as the
campaign store keeps them, campaign.json, trials.jsonl, report.md) and, once everything of
it has finished, result.json. What is on disk is never done again: a plan file is reused, a
recorded trial is not run again (the campaign's --resume), a hand with result.json is read
(unless a plan of it crashed: that plan is made again).
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vftwin.campaign import jobs
from vftwin.campaign.pool import JobFn
from vftwin.campaign.store import SETTINGS_FILE, CampaignStore
from vftwin.errors import InputError, PluginError
from vftwin.storage import atomic_write_json, read_json

RESULT_FILE = "result.json"
REFUSED_FILE = "refused.json"  # task -> why the planner refused its start grasp with this hand
HAND_FILE = "hand.json"
CAMPAIGN_DIR = "campaign"
CONFIRMED = "trust"  # a task is twin-confirmed when its campaign verdict is trust
_AT = re.compile(r" \(at [^()]*:\d+ in [^()]*\)$")  # where the pool's error line says it was


@dataclass
class Evaluation:
    """How hands are evaluated (the same for every hand of a sweep or study)."""

    tasks: list[str]
    trials: int = 0  # twin trials per solved task; 0: plan only
    noise: dict[str, Any] | None = None  # a noise profile's JSON (None: default)
    seed: int = 0
    arm: str | None = None
    planner: dict[str, Any] = field(default_factory=dict)  # campaign planner settings
    catalog_dirs: list[str] = field(default_factory=list)
    workers: int = 1
    pool: str = "local"
    address: str | None = None
    job_timeout_s: float | None = 1800.0
    plan_job: JobFn = jobs.plan_task
    trial_job: JobFn = jobs.twin_trial
    on_note: Callable[[str], None] = lambda s: None


@dataclass(frozen=True)
class HandPoint:
    id: str  # the folder name under the hands folder
    values: dict[str, float]  # axis path -> value
    spec: dict[str, Any]  # the derived hand file
    problem: str | None = None  # why the hand file is implausible (then nothing runs)


@contextmanager
def folder_lock(root: Path, command: str) -> Iterator[None]:
    """Hold ROOT/.lock: one sweep or study process per folder at a time."""
    import fcntl

    root.mkdir(parents=True, exist_ok=True)
    with (root / ".lock").open("w") as fh:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError(f"another `{command}` is running on this folder",
                             str(root)) from None
        yield


def hand_dir(root: Path, point: HandPoint) -> Path:
    return root / point.id


def campaign_dir(root: Path, point: HandPoint) -> Path:
    return hand_dir(root, point) / CAMPAIGN_DIR


class SharedPool:
    """One pool for every plan and campaign of a sweep or study (workers started once, their
    memory caches kept across hands): a campaign's close() leaves it open."""

    def __init__(self, ev: Evaluation) -> None:
        self.ev = ev
        self._pool: Any = None

    def _get(self) -> Any:
        if self._pool is None:
            from vftwin.campaign.runner import make_pool

            self._pool = make_pool(self.ev.pool, self.ev.workers, self.ev.address,
                                   self.ev.job_timeout_s)
        return self._pool

    def submit(self, job_id: str, fn: JobFn, payload: dict[str, Any]) -> None:
        self._get().submit(job_id, fn, payload)

    def wait_one(self) -> Any:
        return self._get().wait_one()

    @property
    def outstanding(self) -> int:
        return 0 if self._pool is None else self._pool.outstanding

    def close(self) -> None:  # a campaign's close: the pool stays for the next hand
        pass

    def shutdown(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool = None


def evaluate(root: Path, points: Sequence[HandPoint], ev: Evaluation,
             pool: SharedPool | None = None) -> list[dict[str, Any]]:
    """The result of every hand (results on disk are read, not made again), in order.
    `pool`: shared with other calls (the caller shuts it down), else one of its own."""
    own = pool is None
    shared = pool or SharedPool(ev)
    try:
        return _evaluate(root, points, ev, shared)
    finally:
        if own:
            shared.shutdown()


def _evaluate(root: Path, points: Sequence[HandPoint], ev: Evaluation,
              pool: SharedPool) -> list[dict[str, Any]]:
    results: dict[str, dict[str, Any]] = {}
    todo: list[HandPoint] = []
    for p in points:
        done = hand_dir(root, p) / RESULT_FILE
        res = read_json(done, "hand result") if done.is_file() else None
        if res is not None and not any(t["status"] == "error" for t in res["tasks"]):
            results[p.id] = res
        else:  # not finished, or a plan crashed (planned again, as a campaign reruns errors)
            todo.append(p)
    for p in todo:
        d = hand_dir(root, p)
        d.mkdir(parents=True, exist_ok=True)
        if not (d / HAND_FILE).is_file():
            atomic_write_json(d / HAND_FILE, p.spec)
    runnable = [p for p in todo if p.problem is None]
    t0 = time.perf_counter()
    plans = _plan_all(root, runnable, ev, pool)
    plan_s = time.perf_counter() - t0
    for p in todo:
        t1 = time.perf_counter()
        summary = (_campaign(root, p, plans.get(p.id, {}), ev, pool) if p.problem is None
                   else None)
        res = _result(root, p, plans.get(p.id, {}), summary, ev)
        res["wall_time_s"] = {"plan_all_hands": round(plan_s, 3),
                              "campaign": round(time.perf_counter() - t1, 3)}
        atomic_write_json(hand_dir(root, p) / RESULT_FILE, res)
        results[p.id] = res
        ev.on_note(f"{p.id}: {res['feasible']}/{len(ev.tasks)} feasible"
                   + (f", {res['confirmed']} confirmed" if ev.trials else ""))
    return [results[p.id] for p in points]


def _planner_for(root: Path, p: HandPoint, ev: Evaluation) -> dict[str, Any]:
    return {**ev.planner, "hand": str((hand_dir(root, p) / HAND_FILE).resolve())}


def _plan_all(root: Path, points: Sequence[HandPoint], ev: Evaluation,
              ex: SharedPool) -> dict[str, dict[str, dict[str, Any]]]:
    """Every (hand, task) plan: from the hand's campaign store, else planned in the pool and
    saved there (a plan that failed to run is not saved: planned again next time)."""
    from vftwin.campaign.runner import plugin_error

    plans: dict[str, dict[str, dict[str, Any]]] = {p.id: {} for p in points}
    refused: dict[str, dict[str, str]] = {}
    missing: list[tuple[HandPoint, str]] = []
    for p in points:
        store = CampaignStore(campaign_dir(root, p))
        rf = hand_dir(root, p) / REFUSED_FILE
        refused[p.id] = read_json(rf, "refused starts") if rf.is_file() else {}
        for t in ev.tasks:
            plan = store.load_plan(t)
            if t in refused[p.id]:
                plans[p.id][t] = {"status": "infeasible", "message": refused[p.id][t]}
            elif plan is None:
                missing.append((p, t))
            else:
                plans[p.id][t] = plan
    if not missing:
        return plans
    by_job = {f"plan:{p.id}:{t}": (p, t) for p, t in missing}
    for job_id, (p, t) in by_job.items():
        ex.submit(job_id, ev.plan_job, {"task": t, "catalog_dirs": ev.catalog_dirs or None,
                                        "planner": _planner_for(root, p, ev)})
    while ex.outstanding:
        res = ex.wait_one()
        p, t = by_job[res.job_id]
        failure = plugin_error(res)
        if failure is not None:
            raise PluginError(failure, f"planning {t} with hand {p.id}")
        why = refused_start(res)
        if res.ok and res.value is not None:
            CampaignStore(campaign_dir(root, p)).save_plan(t, res.value)
            plans[p.id][t] = res.value
        elif why is not None:  # the hand cannot hold the start grasp: infeasible, kept
            refused[p.id][t] = why
            atomic_write_json(hand_dir(root, p) / REFUSED_FILE, refused[p.id])
            plans[p.id][t] = {"status": "infeasible", "message": why}
        else:
            plans[p.id][t] = {"status": "error", "message": f"planning failed: {res.error}"}
    return plans


def refused_start(res: Any) -> str | None:
    """The planner's reason when it refused the task's start grasp (InfeasibleError, exit 3
    of `vftwin plan`): this hand cannot hold the object as the task starts."""
    from vftwin.errors import InfeasibleError

    prefix = f"{InfeasibleError.__name__}: "
    if res.ok or not res.error or not res.error.startswith(prefix):
        return None
    return "infeasible start: " + _AT.sub("", res.error[len(prefix):])


def _campaign(root: Path, p: HandPoint, plans: dict[str, dict[str, Any]],
              ev: Evaluation, pool: SharedPool) -> dict[str, Any] | None:
    """The twin campaign of the hand's solved plans (resumed when its folder holds one)."""
    solved = [t for t in ev.tasks if (plans.get(t) or {}).get("status") == "solved"]
    if ev.trials <= 0 or not solved:
        return None
    from vftwin.campaign import CampaignConfig, run_campaign
    from vftwin.campaign.noise import profile_from_json

    out = campaign_dir(root, p)
    cfg = CampaignConfig(
        out=out, tasks=solved, trials=ev.trials,
        noise=profile_from_json(ev.noise, "sweep settings") if ev.noise else None,
        seed=ev.seed, arm=ev.arm, planner=_planner_for(root, p, ev),
        catalog_dirs=ev.catalog_dirs, resume=(out / SETTINGS_FILE).is_file(),
        workers=ev.workers, pool=ev.pool, address=ev.address, job_timeout_s=ev.job_timeout_s)
    ev.on_note(f"{p.id}: twin campaign of {len(solved)} plans x {ev.trials} trials")
    return run_campaign(cfg, trial_job=ev.trial_job, plan_job=ev.plan_job, pool=pool)


def _result(root: Path, p: HandPoint, plans: dict[str, dict[str, Any]],
            summary: dict[str, Any] | None, ev: Evaluation) -> dict[str, Any]:
    verdicts = {r["task"]: r for r in (summary or {}).get("tasks", [])}
    rows = []
    for t in ev.tasks:
        plan = plans.get(t) or {}
        status = plan.get("status", "not planned") if p.problem is None else "invalid hand"
        v = verdicts.get(t)
        rows.append({
            "task": t,
            "object": t.split("/", 1)[0],
            "status": status,
            "cost": (plan.get("totals") or {}).get("cost") if status == "solved" else None,
            "reason": None if status == "solved" else (plan.get("message") or p.problem
                                                        or "(no reason given)"),
            "verdict": v["verdict"] if v else None,
            "confirmed": (v["verdict"] == CONFIRMED) if v else (False if ev.trials else None),
            "trials": v["completed"] if v else 0,
            "failures": v["failures"] if v else 0,
        })
    objects: dict[str, dict[str, Any]] = {}
    for r in rows:
        o = objects.setdefault(r["object"], {"tasks": 0, "feasible": 0, "confirmed": 0,
                                             "costs": []})
        o["tasks"] += 1
        o["feasible"] += r["status"] == "solved"
        o["confirmed"] += bool(r["confirmed"])
        if r["cost"] is not None:
            o["costs"].append(r["cost"])
    for o in objects.values():
        costs = o.pop("costs")
        o["mean_cost"] = sum(costs) / len(costs) if costs else None
    return {
        "id": p.id,
        "values": p.values,
        "hand_file": f"{p.id}/{HAND_FILE}",
        "problem": p.problem,
        "campaign": f"{p.id}/{CAMPAIGN_DIR}" if summary is not None else None,
        "tasks": rows,
        "objects": objects,
        "feasible": sum(r["status"] == "solved" for r in rows),
        "confirmed": sum(bool(r["confirmed"]) for r in rows),
    }
