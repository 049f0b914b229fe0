"""`vftwin design sweep`: a grid of hands derived from a base hand, each evaluated on the same
tasks (vftwin.design.evaluate), resumable, then reported (vftwin.design.report).

The sweep folder: settings.json (what the sweep is; --resume reads it), hands/<id>/ (one per
hand: hand.json, campaign/, result.json), and the outputs sweep.json, table.csv, plots/ and
index.html, rewritten at the end of every run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vftwin.design.axes import Axis, derive_hand, grid, hand_id, hand_problem, parse_axes
from vftwin.design.evaluate import Evaluation, HandPoint, evaluate
from vftwin.errors import InputError
from vftwin.storage import atomic_write_json, read_json

SWEEP_SCHEMA = "vftwin-design-sweep/1"
SETTINGS_FILE = "settings.json"
HANDS_DIR = "hands"
# settings that must agree for --resume to continue a sweep rather than mix two
RESUME_KEYS = ("base", "axes", "tasks", "trials", "noise", "seed", "arm", "planner")


@dataclass
class SweepConfig:
    out: Path
    base: dict[str, Any] | None = None  # the base hand file (None: from DIR on --resume)
    base_name: str | None = None  # how the user named it (a hand name or a path)
    axes: list[str] | None = None
    tasks: list[str] | None = None
    trials: int | None = None
    noise: dict[str, Any] | None = None
    seed: int | None = None
    arm: str | None = None
    planner: dict[str, Any] | None = None
    catalog_dirs: list[str] = field(default_factory=list)
    resume: bool = False
    workers: int = 1
    pool: str = "local"
    address: str | None = None
    job_timeout_s: float | None = 1800.0


def load_base(name_or_path: str) -> dict[str, Any]:
    """A hand file as a dict, found as `vftwin plan --hand` finds it (validated)."""
    from vftwin.model.hand import HANDS_DIR as SHIPPED
    from vftwin.model.hand import load_hand

    load_hand(name_or_path)  # NotFoundError / InputError in one line
    p = Path(name_or_path)
    if not p.suffix and len(p.parts) == 1:
        p = SHIPPED / f"{name_or_path}.json"
    spec = read_json(p, "hand file")
    if not isinstance(spec, dict):
        raise InputError("expected a hand file (a JSON object)", str(p))
    return spec


def axes_json(axes: list[Axis]) -> list[dict[str, Any]]:
    return [{"path": a.path, "values": list(a.values),
             "factors": list(a.factors) if a.factors is not None else None} for a in axes]


def axes_from_json(items: list[dict[str, Any]]) -> list[Axis]:
    return [Axis(d["path"], tuple(d["values"]),
                 tuple(d["factors"]) if d.get("factors") is not None else None) for d in items]


def _asked(cfg: SweepConfig) -> dict[str, Any]:
    axes = axes_json(parse_axes(cfg.axes, cfg.base)) if cfg.axes and cfg.base else None
    return {"base": cfg.base, "axes": axes, "tasks": cfg.tasks, "trials": cfg.trials,
            "noise": cfg.noise, "seed": cfg.seed, "arm": cfg.arm, "planner": cfg.planner}


def resumed_settings(out: Path | str, schema: str, what: str, folder: str,
                     asked: dict[str, Any], keys: tuple[str, ...]) -> dict[str, Any]:
    """The settings a --resume finds in OUT/settings.json (`what`: "sweep" or "study", in a
    `folder` of that kind), the `keys` of `asked` given (not None) agreeing with them."""
    path = Path(out) / SETTINGS_FILE
    if not path.is_file():
        raise InputError(f"--resume: {out} holds no {what} (no {SETTINGS_FILE}); run "
                         "without --resume to start one")
    old = read_json(path, f"{what} settings")
    if not isinstance(old, dict) or old.get("schema") != schema:
        raise InputError(f"not a {folder}", str(path))
    for k in keys:
        if asked[k] is not None and asked[k] != old.get(k):
            raise InputError(f"--resume with a different {k!r} than the {what} was started "
                             "with: drop that option, or give another --out")
    return old


def start(cfg: SweepConfig) -> dict[str, Any]:
    """The settings in force: from DIR/settings.json on --resume (options given must agree),
    else the options with their defaults, written there."""
    path = Path(cfg.out) / SETTINGS_FILE
    if cfg.resume:
        return resumed_settings(cfg.out, SWEEP_SCHEMA, "sweep", "sweep folder", _asked(cfg),
                                RESUME_KEYS)
    if path.is_file() and any((Path(cfg.out) / HANDS_DIR).glob("*/result.json")):
        raise InputError("holds a sweep already: pass --resume to finish it, or another --out",
                         str(cfg.out))
    if cfg.base is None or not cfg.tasks:
        raise InputError("a sweep needs a base hand and at least one task")
    from vftwin.campaign.noise import load_profile
    from vftwin.planner.settings import campaign_planner

    s = _asked(cfg)
    s["axes"] = s["axes"] or []
    s["base_name"] = cfg.base_name
    s["trials"] = cfg.trials or 0
    s["seed"] = cfg.seed or 0
    s["noise"] = cfg.noise or load_profile("default").to_json()
    s["arm"] = cfg.arm or "panda"
    s["planner"] = campaign_planner({k: v for k, v in (cfg.planner or {}).items()
                                     if k != "hand"})
    s["catalog_dirs"] = cfg.catalog_dirs
    s = {"schema": SWEEP_SCHEMA, **s}
    Path(cfg.out).mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, s)
    return s


def points(settings: dict[str, Any]) -> list[HandPoint]:
    base = settings["base"]
    out = []
    for values in grid(axes_from_json(settings["axes"])):
        spec = derive_hand(base, values)
        out.append(HandPoint(hand_id(values), values, spec, hand_problem(spec)))
    return out


def evaluation(settings: dict[str, Any], cfg: SweepConfig, **kw: Any) -> Evaluation:
    return Evaluation(tasks=settings["tasks"], trials=settings["trials"],
                      noise=settings["noise"], seed=settings["seed"], arm=settings["arm"],
                      planner=settings["planner"], catalog_dirs=settings["catalog_dirs"],
                      workers=cfg.workers, pool=cfg.pool, address=cfg.address,
                      job_timeout_s=cfg.job_timeout_s, **kw)


def run_sweep(cfg: SweepConfig, **kw: Any) -> dict[str, Any]:
    """Run (or finish) the sweep in cfg.out; the sweep document (sweep.json). `kw`: the
    Evaluation's plan_job, trial_job, on_note (tests pass fakes)."""
    from vftwin.design.evaluate import folder_lock
    from vftwin.design.report import write_outputs

    t0 = time.perf_counter()
    root = Path(cfg.out)
    root.mkdir(parents=True, exist_ok=True)
    with folder_lock(root, "vftwin design sweep"):
        settings = start(cfg)
        pts = points(settings)
        results = evaluate(root / HANDS_DIR, pts, evaluation(settings, cfg, **kw))
        doc = {
            "schema": SWEEP_SCHEMA,
            "settings": {k: v for k, v in settings.items() if k not in ("schema", "base")},
            "base_hand": settings["base"].get("name"),
            "workers": cfg.workers,
            "wall_time_s": round(time.perf_counter() - t0, 3),
            "hands": [{**r, "hand_file": f"{HANDS_DIR}/{r['hand_file']}",
                       "campaign": f"{HANDS_DIR}/{r['campaign']}" if r["campaign"] else None}
                      for r in results],
        }
        doc["files"] = write_outputs(root, doc, axes_from_json(settings["axes"]))
        return doc
