"""What `vftwin calibrate --prune` would have saved in a finished calibration (issue 31).

Replays the stored per-object terms of DIR/study.db and every DIR/loo/OBJECT/study.db: for
each guided trial (past the unguided start), the objective's upper bound after each object
in prune order (calibrate.upper_bound's arithmetic on the paper's pooled overlap: the prior,
the finished objects' drop terms, the pooled term at its most); where it falls more than
PRUNE_MARGIN under the best so far, the later objects' twin trials (less those in flight)
count as saved, at their measured time per trial over the workers.

    python tools/prune_replay.py DIR [--records paper] [--workers 2]

Exit 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def replay(db: Path, robot: dict[str, Any], start: int, workers: int) -> dict[str, Any]:
    import optuna
    from optuna.trial import TrialState

    from vftwin.robot.calibrate import IN_FLIGHT, OVERLAP_MAX, PRUNE_MARGIN, prune_order

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.load_study(study_name="vftwin-calibrate", storage=f"sqlite:///{db}")
    order = prune_order(robot)
    best: float | None = None
    run_s = saved_s = 0.0
    pruned: list[int] = []
    for t in study.get_trials(states=(TrialState.COMPLETE,)):
        twin, terms = t.user_attrs["twin"], t.user_attrs["loglik"]
        n = {o: sum(p["trials"] for p in twin[o]["plans"].values()) for o in twin}
        cost = {o: n[o] * (twin[o]["wall_per_trial_s"] or 0.0) / workers for o in twin}
        ran = (t.user_attrs.get("wall_s") or 0.0) > 1.0  # a refit's reused start ran nothing
        run_s += sum(cost.values()) if ran else 0.0
        if ran and best is not None and t.number >= start:
            bound = sum((terms.get("prior") or {}).values()) + OVERLAP_MAX
            for k, o in enumerate(order[:-1]):
                bound += terms["drops"][o]
                if bound < best - PRUNE_MARGIN:
                    rest = order[k + 1 :]
                    n_rest = sum(n[x] for x in rest)
                    per = sum(cost[x] for x in rest) / max(n_rest, 1)
                    saved_s += max(n_rest - IN_FLIGHT * workers, 0) * per
                    pruned.append(t.number)
                    break
        best = float(t.value) if best is None else max(best, float(t.value))
    return {"campaign_min": run_s / 60, "saved_min": saved_s / 60, "pruned": pruned}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", type=Path)
    ap.add_argument("--records", default="paper")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    from vftwin.errors import VftwinError
    from vftwin.robot.calibrate import startup_trials
    from vftwin.robot.records import object_counts, read_records, resolve_dataset

    if not (a.dir / "study.db").is_file():
        print(f"error: {a.dir}: no study.db", file=sys.stderr)
        return 2
    try:
        counts = object_counts(read_records(resolve_dataset(a.records)))
    except VftwinError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    robot = {o: c for o, c in counts.items() if c["trials"] > 0}
    import optuna
    from optuna.trial import TrialState

    main_study = optuna.load_study(
        study_name="vftwin-calibrate", storage=f"sqlite:///{a.dir / 'study.db'}"
    )
    start = startup_trials(len(main_study.get_trials(states=(TrialState.COMPLETE,))))
    total = saved = 0.0
    for db in [a.dir / "study.db", *sorted((a.dir / "loo").glob("*/study.db"))]:
        held = db.parent.name if db.parent != a.dir else None
        r = replay(db, {o: c for o, c in robot.items() if o != held}, start, a.workers)
        print(
            f"{'without ' + held if held else 'main'}: campaigns {r['campaign_min']:.1f} min, "
            f"pruned trials {r['pruned'] or 'none'}, saves {r['saved_min']:.1f} min"
        )
        total, saved = total + r["campaign_min"], saved + r["saved_min"]
    print(
        f"all: campaigns {total:.1f} min, pruning saves {saved:.1f} min "
        f"({100 * saved / max(total, 1e-9):.0f} %)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
