"""Pass/fail by exit status: the twin as a gate before the real robot.

`vftwin simulate --gate` passes a trial that kept the object through every step and ended
with each finger's measured goal overlap at most `tolerance` below the planner's prediction.
`vftwin validate --fail-on LEVEL` passes a campaign in which no task's verdict is LEVEL or
worse (trust < check < avoid; a task without a plan, or whose trials all crashed, is worse
than avoid). Either way a failed gate exits with GATE_FAILED_EXIT.
"""

from __future__ import annotations

from typing import Any

GATE_FAILED_EXIT = 5  # distinct from 2 bad input, 3 infeasible, 4 plugin failure
DEFAULT_TOLERANCE = 0.1  # overlap (fraction of the contact area) the twin may lose
VERDICT_ORDER = ("trust", "check", "avoid", "untested", "no plan")
FAIL_ON_LEVELS = ("check", "avoid")


def trial_gate(res: dict[str, Any], tolerance: float = DEFAULT_TOLERANCE) -> dict[str, Any]:
    """{"passed", "tolerance", "reasons"} for one twin result (`run_trial`'s dict)."""
    reasons: list[str] = []
    if res.get("dropped"):
        where = res.get("drop_step")
        at = "during the grasp" if where is None or where < 0 else f"at step {where + 1}"
        reasons.append(f"dropped {at} ({res.get('drop_reason')})")
    elif res.get("executed_steps") != res.get("n_steps"):
        reasons.append(f"ran {res.get('executed_steps')}/{res.get('n_steps')} steps")
    final = res.get("final") or {}
    measured = final.get("overlap") or {}
    predicted = final.get("predicted_overlap") or {}
    for side in ("left", "right"):
        m, p = measured.get(side), predicted.get(side)
        if m is None or p is None:
            reasons.append(f"no {side} overlap to compare")
        elif m < p - tolerance:
            reasons.append(f"{side} overlap {m:.3f} is more than {tolerance:g} below the "
                           f"predicted {p:.3f}")
    return {"passed": not reasons, "tolerance": tolerance, "reasons": reasons}


def campaign_gate(summary: dict[str, Any], fail_on: str) -> dict[str, Any]:
    """{"passed", "fail_on", "failing": [{task, verdict, basis}]} for a campaign summary
    (basis: the verdict with its failure count and 95 % interval)."""
    if fail_on not in FAIL_ON_LEVELS:
        raise ValueError(f"fail_on must be one of {FAIL_ON_LEVELS}, not {fail_on!r}")
    limit = VERDICT_ORDER.index(fail_on)
    failing = [
        {"task": r["task"], "verdict": r["verdict"], "basis": r.get("verdict_basis")}
        for r in summary["tasks"]
        if VERDICT_ORDER.index(r["verdict"]) >= limit
    ]
    return {"passed": not failing, "fail_on": fail_on, "failing": failing}
