"""Which objects' plans a failure mechanism hits (issue 31): plan files run in the twin under a
noise profile's draws with mechanism values put in, one line per plan and setting.

    python tools/mechanism_probe.py PLAN_DIR [--set NAME=VALUE[,NAME=VALUE] ...]
        [--noise default] [--trials 1] [--only-pivot] [--pivot-alone] [--objects O ...]
        [--json]

`--pivot-alone`: each plan cut to its pivot step, started from the plan's state before it
(the pivot's own sensitivity, ~2 s a trial, without the slides that lead to it). `--set`
may be given several times: each is one setting, run on the same trial seeds (an empty
`--set ''` is the profile as it is). Exit 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.errors import InputError, VftwinError  # noqa: E402


def parse_setting(text: str) -> dict[str, float]:
    """`a=0.1,b=2` as {a: 0.1, b: 2.0} ('' is no change)."""
    out: dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        name, eq, value = part.partition("=")
        if not eq:
            raise InputError(f"--set {text!r}: expected NAME=VALUE")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"--set {text!r}: {value!r} is not a number") from None
    return out


def pivot_index(plan: Any) -> int | None:
    """The index in plan.steps of its first pivot (an arm motion `pivot`), or None."""
    for i, s in enumerate(plan.steps):
        if s.arm is not None and s.arm.motion == "pivot":
            return i
    return None


def pivot_alone(plan: Any, k: int) -> Any:
    """The plan cut to its step k, started from the plan's snapshot before it."""
    start = plan.start if k == 0 else plan.steps[k - 1].after
    return plan.model_copy(update={"start": start, "steps": [plan.steps[k]]})


def run(plan: Any, profile: Any, setting: dict[str, float], seed: int) -> dict[str, Any]:
    from vftwin.campaign.noise import sample_params
    from vftwin.twin.trial import run_trial

    params = {**sample_params(profile, seed, plan.to_json()), **setting}
    res = run_trial(plan, seed=seed, params=params)
    ov = (res.get("final") or {}).get("overlap") or {}
    sides = [float(ov[s]) for s in ("left", "right") if ov.get(s) is not None]
    return {
        "dropped": bool(res["dropped"]),
        "drop_step": res.get("drop_step"),
        "overlap": sum(sides) / len(sides) if sides and not res["dropped"] else None,
        "wall_s": res.get("wall_time_s"),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("plans", type=Path)
    ap.add_argument("--set", dest="settings", action="append", default=None)
    ap.add_argument("--noise", default="default")
    ap.add_argument("--trials", type=int, default=1)
    ap.add_argument("--seed0", type=int, default=0)
    ap.add_argument("--only-pivot", action="store_true", help="only plans with a pivot")
    ap.add_argument("--pivot-alone", action="store_true", help="each plan's pivot step alone")
    ap.add_argument("--objects", nargs="*")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    from vftwin.campaign.noise import load_profile
    from vftwin.twin.plan_check import check_plan

    try:
        settings = [parse_setting(s) for s in (a.settings or [""])]
        profile = load_profile(a.noise)
        files = sorted(a.plans.glob("*.json"))
        if not files:
            raise InputError(f"{a.plans}: no plan files")
        plans = []
        for f in files:
            plan = check_plan(json.loads(f.read_text()))
            if a.objects and plan.object not in a.objects:
                continue
            k = pivot_index(plan)
            if (a.only_pivot or a.pivot_alone) and k is None:
                continue
            plans.append(
                (f.stem, pivot_alone(plan, k) if a.pivot_alone and k is not None else plan)
            )
    except (VftwinError, OSError, ValueError) as e:
        print(f"mechanism_probe: {e}", file=sys.stderr)
        return 2
    rows = []
    for setting in settings:
        t0 = time.perf_counter()
        for name, plan in plans:
            outs = [run(plan, profile, setting, a.seed0 + i) for i in range(a.trials)]
            row = {
                "setting": setting,
                "plan": name,
                "trials": len(outs),
                "dropped": sum(o["dropped"] for o in outs),
                "drop_steps": [o["drop_step"] for o in outs if o["dropped"]],
                "overlap": [round(o["overlap"], 3) for o in outs if o["overlap"] is not None],
            }
            rows.append(row)
            if not a.json:
                print(json.dumps(row), flush=True)
        if not a.json:
            print(f"# {setting}: {time.perf_counter() - t0:.0f} s", flush=True)
    if a.json:
        print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
