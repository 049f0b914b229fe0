"""`vftwin design optimize`: the sweep's evaluation of a hand inside an optuna study.

Objectives: maximise the target tasks twin-confirmed (feasible, with no twin trials), and
minimise a second one the user picks (SECONDS): the hand's normalised change from the base
hand, or the mean plan cost of its feasible tasks. The study is multi-objective; its SQLite
storage (study.db) and the hands evaluated (hands/<id>/, as in a sweep) are in the output
folder, so --resume continues it: a hand evaluated once is read, not planned or tried again.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vftwin.design.axes import (
    Axis,
    base_value,
    derive_hand,
    hand_id,
    hand_problem,
    normalised_change,
    numeric_paths,
    parse_axis,
)
from vftwin.design.evaluate import HandPoint, SharedPool, evaluate
from vftwin.design.sweep import SweepConfig
from vftwin.errors import InputError
from vftwin.storage import atomic_write_bytes, atomic_write_json, atomic_write_text

OPTIMIZE_SCHEMA = "vftwin-design-optimize/1"
SETTINGS_FILE = "settings.json"
STUDY_FILE = "study.db"
STUDY_NAME = "vftwin-design"
SECONDS = {
    "change": "normalised change from the base hand, sqrt(sum (v/v0 - 1)^2) (minimised)",
    "cost": "mean plan cost of the feasible target tasks (minimised; no feasible task: "
            f"{1e6:g})",
}
NO_COST = 1e6  # the second objective `cost` of a hand that plans no target task
FACTOR_DIGITS = 3  # continuous factors rounded to 0.001 of the base value: hands repeat
RESUME_KEYS = ("base", "axes", "tasks", "trials", "noise", "seed", "arm", "planner", "second")
_CONT = re.compile(r"^([-+]?(?:\d+\.?\d*|\.\d+)):([-+]?(?:\d+\.?\d*|\.\d+))$")


@dataclass(frozen=True)
class Param:
    """A study variable: a continuous factor range (lo, hi) or an axis' discrete values."""

    path: str
    lo: float | None = None  # factors of the base value
    hi: float | None = None
    choices: tuple[float, ...] | None = None  # absolute values

    def to_json(self) -> dict[str, Any]:
        return {"path": self.path, "lo": self.lo, "hi": self.hi,
                "choices": list(self.choices) if self.choices is not None else None}


def parse_param(text: str, base: dict[str, Any]) -> Param:
    """`PATH=LO:HI` (a continuous factor range), else an axis as `design sweep` takes it."""
    path, _, spec = text.partition("=")
    m = _CONT.match(spec.replace(" ", ""))
    if m and path.strip() in numeric_paths(base):
        lo, hi = float(m[1]), float(m[2])
        if not 0 < lo < hi:
            raise InputError(f"--axis {text!r}: LO:HI needs 0 < LO < HI (factors of the base "
                             "value)")
        return Param(path.strip(), lo=lo, hi=hi)
    ax: Axis = parse_axis(text, base)
    return Param(ax.path, choices=ax.values)


@dataclass
class OptimizeConfig(SweepConfig):
    """A sweep's settings (the hand, the tasks, the campaign, the pools) and the study's."""

    second: str | None = None  # the second objective (SECONDS); None: "change"
    n_trials: int = 20


def _start(cfg: OptimizeConfig) -> dict[str, Any]:
    from vftwin.design import sweep

    path = Path(cfg.out) / SETTINGS_FILE
    asked = {"base": cfg.base, "tasks": cfg.tasks, "trials": cfg.trials, "noise": cfg.noise,
             "seed": cfg.seed, "arm": cfg.arm, "planner": cfg.planner, "second": cfg.second,
             "axes": [parse_param(a, cfg.base).to_json() for a in cfg.axes]
             if cfg.axes and cfg.base else None}
    if cfg.resume:
        return sweep.resumed_settings(cfg.out, OPTIMIZE_SCHEMA, "study", "design study folder",
                                      asked, RESUME_KEYS)
    if (Path(cfg.out) / STUDY_FILE).exists():
        raise InputError("holds a study already: pass --resume to continue it, or another "
                         "--out", str(cfg.out))
    if cfg.second is not None and cfg.second not in SECONDS:
        raise InputError(f"--second must be one of {', '.join(SECONDS)}, not {cfg.second!r}")
    if cfg.base is None or not cfg.tasks or not asked["axes"]:
        raise InputError("a study needs a base hand, at least one --axis and one task")
    tmp = sweep.SweepConfig(out=cfg.out, base=cfg.base, tasks=cfg.tasks, trials=cfg.trials,
                            noise=cfg.noise, seed=cfg.seed, arm=cfg.arm, planner=cfg.planner,
                            catalog_dirs=cfg.catalog_dirs)
    s = sweep.start(tmp)  # the sweep's defaults, written as sweep settings first
    s = {**s, "schema": OPTIMIZE_SCHEMA, "axes": asked["axes"],
         "second": cfg.second or "change"}
    atomic_write_json(path, s)
    return s


def _values(trial: Any, params: list[Param], base: dict[str, Any]) -> dict[str, float]:
    out = {}
    for p in params:
        if p.choices is not None:
            out[p.path] = float(trial.suggest_categorical(p.path, list(p.choices)))
        else:
            f = trial.suggest_float(p.path, p.lo, p.hi)
            out[p.path] = float(f"{base_value(base, p.path) * round(f, FACTOR_DIGITS):.10g}")
    return out


def _base_params(params: list[Param], base: dict[str, Any]) -> dict[str, float]:
    """The base hand as study parameters (factor 1, or its value where it is a choice)."""
    out = {}
    for p in params:
        if p.choices is None:
            if p.lo is not None and p.hi is not None and p.lo <= 1.0 <= p.hi:
                out[p.path] = 1.0
        elif base_value(base, p.path) in p.choices:
            out[p.path] = base_value(base, p.path)
    return out


def _params(settings: dict[str, Any]) -> list[Param]:
    return [Param(d["path"], d.get("lo"), d.get("hi"),
                  tuple(d["choices"]) if d.get("choices") is not None else None)
            for d in settings["axes"]]


def second_value(kind: str, base: dict[str, Any], res: dict[str, Any]) -> float:
    if kind == "change":
        return normalised_change(base, res["values"])
    costs = [t["cost"] for t in res["tasks"] if t["cost"] is not None]
    return sum(costs) / len(costs) if costs else NO_COST


def _fail_stale(study: Any) -> list[dict[str, Any]]:
    """Trials left RUNNING by a killed run: marked failed, their parameters queued again (the
    hand's evaluation on disk is reused, so nothing finished runs again)."""
    from optuna.trial import TrialState

    again = []
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study._storage.set_trial_state_values(t._trial_id, TrialState.FAIL)
        again.append(dict(t.params))
    for params in again:
        study.enqueue_trial(params)
    return again


def run_study(cfg: OptimizeConfig, **kw: Any) -> dict[str, Any]:
    """Run (or continue) the study in cfg.out until it holds cfg.n_trials finished trials;
    the study document (study.json). `kw`: the Evaluation's plan_job, trial_job, on_note."""
    import optuna
    from optuna.trial import TrialState

    from vftwin.design import sweep
    from vftwin.design.evaluate import folder_lock

    t0 = time.perf_counter()
    root = Path(cfg.out)
    root.mkdir(parents=True, exist_ok=True)
    with folder_lock(root, "vftwin design optimize"):
        settings = _start(cfg)
        base, params, kind = settings["base"], _params(settings), settings["second"]
        ev = sweep.evaluation(settings, sweep.SweepConfig(
            out=root, workers=cfg.workers, pool=cfg.pool, address=cfg.address,
            job_timeout_s=cfg.job_timeout_s), **kw)
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        study = optuna.create_study(
            study_name=STUDY_NAME, storage=f"sqlite:///{(root / STUDY_FILE).resolve()}",
            directions=["maximize", "minimize"], load_if_exists=True,
            sampler=optuna.samplers.TPESampler(seed=settings["seed"]))
        requeued = _fail_stale(study)
        if not study.trials:  # the base hand first: the front always shows where one starts
            study.enqueue_trial(_base_params(params, base))
        first = "confirmed" if settings["trials"] else "feasible"

        def objective(trial: Any) -> tuple[float, float]:
            values = _values(trial, params, base)
            spec = derive_hand(base, values)
            point = HandPoint(hand_id(values), values, spec, hand_problem(spec))
            (res,) = evaluate(root / sweep.HANDS_DIR, [point], ev, pool)
            trial.set_user_attr("hand", point.id)
            return float(res[first]), second_value(kind, base, res)

        done = len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))
        ran = max(0, cfg.n_trials - done)
        pool = SharedPool(ev)
        try:
            if ran:
                study.optimize(objective, n_trials=ran)
        finally:
            pool.shutdown()
        doc = study_document(study, settings, first, kind)
        doc |= {"wall_time_s": round(time.perf_counter() - t0, 3), "ran_trials": ran,
                "requeued_after_kill": len(requeued), "workers": cfg.workers}
        write_outputs(root, doc)
        return doc


def study_document(study: Any, settings: dict[str, Any], first: str,
                   kind: str) -> dict[str, Any]:
    from optuna.trial import TrialState

    trials = [{"number": t.number, "hand": t.user_attrs.get("hand"), "params": t.params,
               first: t.values[0], kind: t.values[1]}
              for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))]
    pareto = sorted({t.number for t in study.best_trials})
    return {"schema": OPTIMIZE_SCHEMA, "objectives": [f"{first} (maximised)", SECONDS[kind]],
            "first": first, "second": kind, "tasks": settings["tasks"],
            "twin_trials": settings["trials"], "trials": trials,
            "pareto": [t for t in trials if t["number"] in pareto]}


def pareto_markdown(doc: dict[str, Any]) -> str:
    first, kind = doc["first"], doc["second"]
    paths = sorted({p for t in doc["trials"] for p in t["params"]})
    head = ["trial", "hand", *paths, f"tasks {first} (of {len(doc['tasks'])})", kind]
    lines = [f"# Pareto front ({len(doc['pareto'])} of {len(doc['trials'])} trials)", "",
             f"Objectives: {doc['objectives'][0]}; {doc['objectives'][1]}. Parameters: "
             "factors of the base value for a LO:HI axis, else the value (SI).", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for t in sorted(doc["pareto"], key=lambda t: (-t[first], t[kind])):
        cells = [str(t["number"]), f"[{t['hand']}](hands/{t['hand']}/)",
                 *[f"{t['params'].get(p, float('nan')):.4g}" for p in paths],
                 f"{t[first]:g}", f"{t[kind]:.4g}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def pareto_png(doc: dict[str, Any]) -> bytes:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first, kind = doc["first"], doc["second"]
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    xs = [t[kind] for t in doc["trials"]]
    ax.scatter(xs, [t[first] for t in doc["trials"]], s=14, color="#999", label="trials")
    front = sorted(doc["pareto"], key=lambda t: t[kind])
    ax.plot([t[kind] for t in front], [t[first] for t in front], "o-", color="#c0392b",
            drawstyle="steps-post", label="Pareto front")
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.set_xlabel(kind if kind != "change" else "normalised change from the base hand")
    ax.set_ylabel(f"tasks {first}")
    if any(math.isfinite(x) for x in xs):
        ax.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120)
    plt.close(fig)
    return buf.getvalue()


def write_outputs(root: Path, doc: dict[str, Any]) -> None:
    doc["files"] = {"study": "study.json", "pareto": "pareto.md", "plot": "pareto.png",
                    "storage": STUDY_FILE}
    atomic_write_text(root / "pareto.md", pareto_markdown(doc))
    atomic_write_bytes(root / "pareto.png", pareto_png(doc))
    atomic_write_json(root / "study.json", doc)
