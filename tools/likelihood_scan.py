"""The calibration's likelihood at given parameter values (issue 31): a profile-likelihood scan
where a study's TPE trials are too few. Each setting runs the same twin campaign a
`vftwin calibrate` study trial runs (every plan of the dataset, the same trial seeds) and
prints per object the twin's drops, the 95 % predictive interval of the robot's count, the
log-likelihood's terms and the pooled overlap.

    python tools/likelihood_scan.py RECORDS --plans DIR --set NAME=VALUE[,NAME=VALUE] ...
        [--base default] [--trials-per-plan 4] [--workers 1] [--json]

RECORDS: a robot-trials file or a shipped dataset's name (`paper`). Exit 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.errors import VftwinError  # noqa: E402


def records_path(name: str) -> Path:
    p = Path(name)
    if p.is_file():
        return p
    return ROOT / "vftwin" / "data" / "robot" / f"{name}.jsonl"


def main(argv: list[str] | None = None) -> int:
    from tools.mechanism_probe import parse_setting

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("records")
    ap.add_argument("--plans", type=Path, required=True)
    ap.add_argument("--set", dest="settings", action="append", required=True)
    ap.add_argument("--base", default="default")
    ap.add_argument("--trials-per-plan", type=int, default=4)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    from vftwin.campaign.noise import load_profile
    from vftwin.robot.calibrate import Setup, _pool, load, twin_campaign
    from vftwin.robot.fit import per_object
    from vftwin.robot.likelihood import loglik, pooled_overlap

    try:
        settings = [parse_setting(s) for s in a.settings]
        names = sorted({k for s in settings for k in s})
        setup = load(
            Setup(
                records_path(a.records),
                names,
                Path(tempfile.mkdtemp()),
                plans_dir=a.plans,
                base=load_profile(a.base),
                trials_per_plan=a.trials_per_plan,
                seed=a.seed,
                workers=a.workers,
            )
        )
    except VftwinError as e:
        print(f"likelihood_scan: {e}", file=sys.stderr)
        return 2
    rows: list[dict[str, Any]] = []
    pool = _pool(setup)
    try:
        for values in settings:
            t0 = time.perf_counter()
            twin = twin_campaign(setup, values, pool)
            ll = loglik(setup.robot, twin)
            pred = per_object(setup.robot, {"twin": twin})
            row = {
                "values": values,
                "loglik": ll,
                "wall_s": round(time.perf_counter() - t0, 1),
                "pooled_overlap": pooled_overlap(setup.robot, twin, list(setup.robot)),
                "objects": {
                    o: {
                        "twin": f"{p['twin_dropped']}/{p['twin_trials']}",
                        "robot": f"{setup.robot[o]['dropped']}/{setup.robot[o]['trials']}",
                        "pi95": p["pi95"],
                        "inside": p["inside"],
                        "overlap": p["overlap"],
                    }
                    for o, p in pred.items()
                },
            }
            rows.append(row)
            if not a.json:
                print(json.dumps(row), flush=True)
    finally:
        pool.close()
    if a.json:
        print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
