"""Calibrate the noise profile's physical parameters against robot trial records (optuna).

Each optuna trial proposes values for the chosen parameters (robot/params.py), puts them into
the base profile, runs a small twin campaign of the dataset's plans (`trials_per_plan` twin
trials of every plan, through the campaign pool, the same trial seeds in every optuna trial:
common random numbers) and scores the robot's outcomes (robot/likelihood.py). The study lives
in DIR/study.db (SQLite): the same command again resumes it up to `budget` trials; a trial a
killed run left RUNNING is marked failed and proposed again. Proposals are deterministic in
(seed, number of finished trials, their history), so a killed and resumed study finishes as
the same study an uninterrupted run gives. The first trial is the base profile unchanged.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from vftwin.campaign import jobs
from vftwin.campaign.noise import NoiseProfile, sample_params
from vftwin.campaign.pool import JobFn, JobResult, call_job
from vftwin.campaign.seeds import trial_seed
from vftwin.errors import InputError
from vftwin.robot.likelihood import loglik
from vftwin.robot.params import CAL_PARAMS, apply, base_value, check_params
from vftwin.robot.records import Record, object_counts, read_records
from vftwin.schemas.robot import RobotTrial
from vftwin.storage import read_bytes_limited, read_json

STUDY_NAME = "vftwin-calibrate"
STUDY_FILE = "study.db"
RUNNABLE = ("solved", "partial")
# twin trials of each plan below which `vftwin calibrate` warns: at 2, a plan's 0/2 is
# Beta(0.5, 2.5), mean 17 %, so the square prism's 0/8 still fits the robot's 4/15 and the
# likelihood is flat in the drop mechanisms (measured, docs/robot.md)
MIN_TRIALS_PER_PLAN = 4


class SerialPool:
    """Jobs run one after the other in this process (tests, and a fake twin)."""

    def __init__(self) -> None:
        self._queue: list[tuple[str, JobFn, dict[str, Any]]] = []

    def submit(self, job_id: str, fn: JobFn, payload: dict[str, Any]) -> None:
        self._queue.append((job_id, fn, payload))

    def wait_one(self) -> JobResult:
        job_id, fn, payload = self._queue.pop(0)
        ok, value, err = call_job(fn, payload)
        return JobResult(job_id, ok, value, err)

    @property
    def outstanding(self) -> int:
        return len(self._queue)

    def close(self) -> None:
        self._queue.clear()


@dataclass
class Setup:
    """What a calibration fits and how it runs the twin."""

    records_path: Path
    params: list[str]
    out: Path
    budget: int = 20
    plans_dir: Path | None = None
    base: NoiseProfile | None = None
    trials_per_plan: int = 2
    seed: int = 0
    arm: str = "panda"
    workers: int = 1
    pool: str = "local"
    job_timeout_s: float | None = 600.0
    trial_job: JobFn = jobs.twin_trial
    make_pool: Callable[[], Any] | None = None  # tests: a SerialPool
    on_trial: Callable[[dict[str, Any]], None] | None = None
    # leave one object out, refitted: per object a study of loo_budget trials on the others
    # (DIR/loo/OBJECT/study.db), then loo_trials_per_plan twin trials of its plans (default:
    # trials_per_plan) under their best values; 0: no refit
    loo_budget: int = 0
    loo_trials_per_plan: int | None = None
    # objects left out of the fit (a leave-one-object-out refit): their records stay out of
    # the likelihood and their plans out of the study's twin campaigns
    exclude: list[str] = field(default_factory=list)
    records: list[Record] = field(default_factory=list)
    plans: dict[str, dict[str, Any]] = field(default_factory=dict)
    robot: dict[str, dict[str, Any]] = field(default_factory=dict)
    held_out: dict[str, dict[str, Any]] = field(default_factory=dict)
    # twin results already run, per (values, object): a refit's study trial that proposes
    # values the main study ran (its first trials: the base profile and the same seeded
    # random start) takes the other objects' results from there instead of running them again
    memo: dict[tuple[str, str], dict[str, Any]] = field(default_factory=dict)


def plan_file_for(task: str, rec: Record | None, setup: Setup) -> Path:
    if isinstance(rec, RobotTrial) and rec.plan is not None and rec.plan.file:
        p = Path(rec.plan.file)
        return p if p.is_absolute() else setup.records_path.parent / p
    name = task.replace("/", "__") + ".json"
    for d in ([setup.plans_dir] if setup.plans_dir else []) + [setup.records_path.parent /
                                                                "plans"]:
        if (d / name).is_file():
            return d / name
    where = f"--plans {setup.plans_dir}" if setup.plans_dir else "no --plans folder"
    raise InputError(f"no plan file for task {task} ({where}; a folder of plan files named "
                     "OBJECT__N.json, e.g. `python tools/paper_plans.py DIR` writes the "
                     "authors' plans of the paper's tasks)")


def load(setup: Setup) -> Setup:
    """Read the records, the robot's counts and every plan the likelihood needs."""
    from vftwin.model.catalog import Catalog

    setup.records = read_records(setup.records_path)
    setup.robot = object_counts(setup.records)
    check_params(setup.params)
    first_rec: dict[str, Record] = {}
    for r in setup.records:
        if isinstance(r, RobotTrial):
            first_rec.setdefault(r.task, r)
    for obj, c in setup.robot.items():
        tasks = c["tasks"] if c["tasks"] is not None else Catalog([]).task_ids(obj)
        if c["by_task"]:
            tasks = sorted(c["by_task"])
        c["plan_tasks"] = tasks
        for task in tasks:
            path = plan_file_for(task, first_rec.get(task), setup)
            rec = first_rec.get(task)
            if isinstance(rec, RobotTrial) and rec.plan is not None and rec.plan.sha256:
                got = hashlib.sha256(read_bytes_limited(path, "plan file")).hexdigest()
                if got != rec.plan.sha256:
                    raise InputError(f"plan of {task} is not the one the robot ran (its sha256 "
                                     f"is {got[:12]}..., the record's {rec.plan.sha256[:12]}...)",
                                     str(path))
            plan = read_json(path, "plan file")
            if not isinstance(plan, dict) or plan.get("task") != task:
                raise InputError(f"not the plan of {task}", str(path))
            if plan.get("status") not in RUNNABLE:
                raise InputError(f"the plan of {task} has status {plan.get('status')!r}; the "
                                 "twin runs solved or partial plans", str(path))
            setup.plans[task] = plan
    setup.robot = {o: c for o, c in setup.robot.items() if c["trials"] > 0}
    unknown = [o for o in setup.exclude if o not in setup.robot]
    if unknown:
        raise InputError(f"cannot leave out {unknown[0]!r}: no trials of it in the records",
                         str(setup.records_path))
    setup.held_out = {o: setup.robot[o] for o in setup.exclude}
    setup.robot = {o: c for o, c in setup.robot.items() if o not in setup.exclude}
    if not setup.robot:
        raise InputError("no trials that completed or dropped", str(setup.records_path))
    return setup


def _pool(setup: Setup) -> Any:
    if setup.make_pool is not None:
        return setup.make_pool()
    from vftwin.campaign.runner import make_pool

    return make_pool(setup.pool, setup.workers, None, setup.job_timeout_s)


def twin_campaign(setup: Setup, values: dict[str, float], pool: Any) -> dict[str, Any]:
    """Per object: per plan trials and drops, the held trials' mean overlap and its standard
    error, under the base profile with `values` put in."""
    base = setup.base.params if setup.base else {}
    profile = NoiseProfile("calibrating", "", apply(base, values))
    key = json.dumps(values, sort_keys=True)
    known = {o: setup.memo[(key, o)] for o in setup.robot if (key, o) in setup.memo}
    tasks = {t: o for o, c in setup.robot.items() for t in c["plan_tasks"] if o not in known}
    for task in tasks:
        plan = setup.plans[task]
        for i in range(setup.trials_per_plan):
            seed = trial_seed(setup.seed, task, i)
            pool.submit(f"{task}#{i}", setup.trial_job,
                        {"plan": plan, "arm": setup.arm, "seed": seed,
                         "params": sample_params(profile, seed, plan)})
    out: dict[str, Any] = {o: {"plans": {t: {"trials": 0, "dropped": 0} for t in c["plan_tasks"]},
                               "overlaps": [], "errors": 0, "wall_s": []}
                           for o, c in setup.robot.items() if o not in known}
    first_error = None
    while pool.outstanding:
        r = pool.wait_one()
        task = r.job_id.rsplit("#", 1)[0]
        o = out[tasks[task]]
        if not r.ok or r.value is None:
            o["errors"] += 1
            first_error = first_error or f"{task}: {r.error}"
            continue
        v = r.value
        o["plans"][task]["trials"] += 1
        if v.get("wall_time_s") is not None:
            o["wall_s"].append(float(v["wall_time_s"]))
        if v.get("dropped"):
            o["plans"][task]["dropped"] += 1
            continue
        ov = ((v.get("final") or {}).get("overlap") or {})
        sides = [float(ov[s]) for s in ("left", "right") if ov.get(s) is not None]
        if sides:
            o["overlaps"].append(sum(sides) / len(sides))
    for name, o in out.items():
        o["plans"] = {t: p for t, p in o["plans"].items() if p["trials"] > 0}
        if not o["plans"]:
            raise InputError(f"every twin trial of {name} failed (first: {first_error})")
        xs = o.pop("overlaps")
        o["held"] = len(xs)
        o["overlap_mean"] = float(np.mean(xs)) if xs else None
        o["overlap_se"] = (float(np.std(xs, ddof=1) / math.sqrt(len(xs))) if len(xs) > 1
                           else 0.1)
        ws = o.pop("wall_s")
        o["wall_per_trial_s"] = float(np.mean(ws)) if ws else None
    return {**{o: dict(v) for o, v in known.items()}, **out}


def _settings(setup: Setup) -> dict[str, Any]:
    data = read_bytes_limited(setup.records_path, "robot trials file")
    return {
        "records_sha256": hashlib.sha256(data).hexdigest(),
        "params": setup.params,
        "ranges": {p: [CAL_PARAMS[p].low, CAL_PARAMS[p].high] for p in setup.params},
        "base": setup.base.to_json() if setup.base else None,
        "trials_per_plan": setup.trials_per_plan,
        "seed": setup.seed,
        "arm": setup.arm,
        **({"exclude": sorted(setup.exclude)} if setup.exclude else {}),
        "plans_sha256": {t: hashlib.sha256(json.dumps(p, sort_keys=True).encode()).hexdigest()
                         for t, p in sorted(setup.plans.items())},
    }


def sqlite_storage(path: Path) -> Any:
    """optuna's SQLite storage in WAL mode with normal syncing: a commit per trial step
    without an fsync each (a crash loses at most the last commits, which a resume re-runs);
    several processes may share it."""
    from optuna.storages import RDBStorage
    from sqlalchemy import event
    from sqlalchemy.engine import Engine

    def _pragmas(conn: Any, _record: Any) -> None:
        cur = conn.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute("PRAGMA synchronous=NORMAL")
        cur.close()

    url = f"sqlite:///{path.resolve()}"
    storage = RDBStorage(url, engine_kwargs={"connect_args": {"timeout": 60}})
    engine: Engine = storage.engine
    event.listen(engine, "connect", _pragmas)
    engine.dispose()  # connections made before the listener get the pragmas on reconnect
    return storage


def open_study(setup: Setup) -> Any:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    setup.out.mkdir(parents=True, exist_ok=True)
    storage = sqlite_storage(setup.out / STUDY_FILE)
    study = optuna.create_study(study_name=STUDY_NAME, storage=storage, direction="maximize",
                                load_if_exists=True)
    want = _settings(setup)
    have = study.user_attrs.get("settings")
    if have is None:
        study.set_user_attr("settings", want)
    elif have != want:
        diff = sorted(k for k in want if want[k] != have.get(k))
        raise InputError(f"holds a calibration with other settings ({', '.join(diff)} differ): "
                         "use another --out, or the same options to resume it",
                         str(setup.out))
    return study


def _distributions(setup: Setup) -> dict[str, Any]:
    from optuna.distributions import FloatDistribution

    return {p: FloatDistribution(CAL_PARAMS[p].low, CAL_PARAMS[p].high) for p in setup.params}


def run_study(setup: Setup) -> Any:
    """Run (or resume) the study up to `budget` finished trials; returns the optuna study."""
    from optuna.samplers import TPESampler
    from optuna.trial import TrialState

    study = open_study(setup)
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(t.number, state=TrialState.FAIL)  # left by a killed run: proposed again
    dists = _distributions(setup)
    base = setup.base.params if setup.base else {}
    pool = _pool(setup)
    try:
        while True:
            done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
            if len(done) >= setup.budget:
                break
            waiting = study.get_trials(deepcopy=False, states=(TrialState.WAITING,))
            if not done and not waiting:
                study.enqueue_trial({p: base_value(p, base) for p in setup.params},
                                    user_attrs={"base": True})
            study.sampler = TPESampler(seed=setup.seed * 100_003 + len(done),
                                       n_startup_trials=max(3, min(10, setup.budget // 3)))
            trial = study.ask(dists)
            values = {p: float(trial.params[p]) for p in setup.params}
            t0 = time.perf_counter()
            twin = twin_campaign(setup, values, pool)
            ll = loglik(setup.robot, twin)
            trial.set_user_attr("twin", twin)
            trial.set_user_attr("loglik", ll)
            trial.set_user_attr("wall_s", time.perf_counter() - t0)
            study.tell(trial, ll["total"])
            if setup.on_trial:
                setup.on_trial({"number": trial.number, "values": values, "loglik": ll["total"],
                                "done": len(done) + 1, "budget": setup.budget})
    finally:
        pool.close()
    return study


def history(study: Any) -> list[dict[str, Any]]:
    """The finished trials in order: values, log-likelihood, twin results."""
    from optuna.trial import TrialState

    return [{"number": t.number, "values": dict(t.params), "loglik": float(t.value),
             "terms": t.user_attrs["loglik"], "twin": t.user_attrs["twin"],
             "wall_s": t.user_attrs.get("wall_s"), "base": bool(t.user_attrs.get("base"))}
            for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))]


def calibrate(setup: Setup) -> dict[str, Any]:
    """Load, run (or resume) the study, and write DIR/profile.json, fit.json, report.md and
    calibration.png; returns the fit with the files."""
    from vftwin.campaign.noise import load_profile_file
    from vftwin.robot import fit as fitting
    from vftwin.robot.report import write_outputs

    load(setup)
    study = run_study(setup)
    hist = history(study)
    base_doc = setup.base.to_json() if setup.base else None
    result = fitting.summary(setup.robot, hist, setup.params, base_doc)
    meta = {"records": str(setup.records_path), "base": setup.base.name if setup.base else "none",
            "budget": setup.budget, "trials_per_plan": setup.trials_per_plan, "arm": setup.arm,
            "seed": setup.seed, "workers": setup.workers, "out": str(setup.out),
            "profile_name": f"calibrated-{setup.records_path.stem}", "history": hist}
    if setup.loo_budget > 0:
        result["loo_select"] = result["loo"]  # the in-study selection, kept for comparison
        result["loo"] = refit_leave_one_out(setup, hist)
        result["loo_inside"] = sum(v["inside"] for v in result["loo"].values())
        result["pooled_overlap"]["loo"] = _refit_pooled(setup.robot, result["loo"])
        result["loo_refit"] = True
    else:
        result["loo_refit"] = False
    files = write_outputs(setup.out, result, meta)
    load_profile_file(files["profile"])  # what --noise FILE reads: it must take it
    return {**result, "files": files, "meta": meta}


LOO_DIR = "loo"
PREDICTION_FILE = "prediction.json"


def refit_leave_one_out(setup: Setup, main: list[dict[str, Any]] | None = None
                        ) -> dict[str, Any]:
    """Leave one object out, refitted: for each object, a study of its own (DIR/loo/OBJECT/,
    `loo_budget` trials, resumable like the main one) on the other objects' records only (the
    held-out object's records are out of the likelihood and its plans out of the twin
    campaigns), then a twin campaign of the held-out object's plans under that study's best
    values predicts its drop count (95 % predictive interval) and overlap. A refit's trial
    whose values the main study (`main`, its history) or an earlier refit ran reuses those
    objects' results (the same trial seeds give the same twin trials) and runs only the
    objects no one ran at those values: the refits start as the main study did (the base
    profile, the same seeded random proposals) and then go their own way, TPE guided by the
    other objects only. The prediction reuses them too (at the study's trials per plan).

    The robot's pooled overlap figure (overlap_of "all") is one number over every object: a
    refit without an object still compares the others with it (the figure cannot be split)."""
    from vftwin.robot import fit as fitting
    from vftwin.storage import atomic_write_json

    memo = {(json.dumps(h["values"], sort_keys=True), o): r for h in (main or [])
            for o, r in h["twin"].items()}
    out: dict[str, Any] = {}
    for i, obj in enumerate(setup.robot):
        report = setup.on_trial
        tell = (None if report is None else
                lambda t, obj=obj, report=report: report({**t, "study": f"without {obj}"}))
        sub = load(replace(setup, out=setup.out / LOO_DIR / obj, budget=setup.loo_budget,
                           exclude=[obj], loo_budget=0, records=[], plans={}, robot={},
                           held_out={}, on_trial=tell, memo=memo))
        t0 = time.perf_counter()
        hist = history(run_study(sub))
        # the next refits reuse these objects' results for the values this one ran
        memo.update({(json.dumps(h["values"], sort_keys=True), o): r for h in hist
                     for o, r in h["twin"].items()})
        best = max(hist, key=lambda h: h["loglik"])
        # at the study's trials per plan, the held-out object's campaign under the best
        # values is the one the main study (or a refit without another object) ran, if one
        # ran those values: the same trial seeds give the same twin trials, so it is reused
        tpp = setup.loo_trials_per_plan or setup.trials_per_plan
        per = replace(sub, robot=dict(sub.held_out), trials_per_plan=tpp,
                      memo=memo if tpp == setup.trials_per_plan else {})
        cache = sub.out / PREDICTION_FILE
        key = {"values": best["values"], "trials_per_plan": per.trials_per_plan}
        have = read_json(cache, "prediction") if cache.is_file() else None
        if isinstance(have, dict) and have.get("key") == key:
            twin = have["twin"]
        else:
            pool = _pool(per)
            try:
                twin = twin_campaign(per, best["values"], pool)
            finally:
                pool.close()
            atomic_write_json(cache, {"key": key, "twin": twin})
        out[obj] = {"trial": best["number"], "values": best["values"],
                    "fitted_on": list(sub.robot), "budget": setup.loo_budget,
                    "loglik_rest": best["loglik"], "wall_s": time.perf_counter() - t0,
                    **fitting.prediction(setup.robot[obj], twin[obj], 1000 + i)}
    return out


def _refit_pooled(robot: dict[str, Any], loo: dict[str, Any]) -> float | None:
    """Mean overlap of held trials over the objects, each predicted by its own refit."""
    pairs = [(max(robot[o]["trials"] - robot[o]["dropped"], 0), v["overlap"])
             for o, v in loo.items() if v.get("overlap") is not None]
    if not pairs:
        return None
    w = np.array([p[0] for p in pairs], dtype=float)
    w = np.ones_like(w) if w.sum() <= 0 else w
    return float(np.dot(w / w.sum(), [p[1] for p in pairs]))
