"""Closed loop against open loop: one line per closed-loop trial, and the side-by-side
comparison of two campaigns run on the same trial seeds (`vftwin validate --compare-loops`)."""

from __future__ import annotations

import math
import statistics
from pathlib import Path
from typing import Any

from vftwin.campaign.stats import mean_std, wilson_interval
from vftwin.storage import atomic_write_json, atomic_write_text

COMPARE_SCHEMA = "vftwin-loop-comparison/1"
# Yan, Ding, Zhou, Spiers, arXiv 2503.02738 (2025): a learned variable-friction controller's
# final contact error; the paper (open loop, real robot): about 70 % goal overlap
LEARNED_CONTROLLER = {"position_mm": 2.7, "orientation_deg": 1.9}
PAPER_OVERLAP = 0.70


def control_line(c: dict[str, Any]) -> str:
    return (f"closed loop: {c['executed_steps']} steps, {c['replans']} re-plans, "
            f"{c['planning_time_s']:.3f} s planning; stopped: {c.get('stop_reason')}")


def _final_errors(rec: dict[str, Any]) -> tuple[float | None, float | None]:
    """(position mm, orientation deg) of the final contact against the plan's prediction of
    that step: the last step's centroid error (worst finger) and rotation error."""
    steps = rec.get("steps") or []
    if not steps:
        return None, None
    last = steps[-1]
    return last.get("centroid_error_mm"), last.get("rotation_error_deg")


def _median(xs: list[float]) -> float | None:
    return statistics.median(xs) if xs else None


def cost_executed(rec: dict[str, Any], plan: dict[str, Any] | None) -> float | None:
    """What a trial executed, in the planner's cost: the controller's sum in closed loop, the
    plan's first `executed_steps` steps in open loop."""
    c = rec.get("control") or {}
    if c.get("cost_executed") is not None:
        return float(c["cost_executed"])
    if plan is None or rec.get("executed_steps") is None:
        return None
    return sum(float(s.get("cost", 0.0)) for s in plan["steps"][: int(rec["executed_steps"])])


def loop_stats(records: list[dict[str, Any]], plans: dict[str, Any] | None = None
               ) -> dict[str, Any]:
    """One loop's columns: failure rate and interval, overlap per finger (held trials),
    steps, cost executed, final contact error, re-plans and planning time."""
    ok = [r for r in records if r.get("status") == "ok"]
    held = [r for r in ok if not r.get("dropped")]
    k, n = sum(bool(r.get("dropped")) for r in ok), len(ok)
    lo, hi = wilson_interval(k, n)
    pos, ang = [], []
    for r in held:
        p, a = _final_errors(r)
        if p is not None:
            pos.append(float(p))
        if a is not None:
            ang.append(float(a))
    ctl = [r.get("control") or {} for r in ok]
    plan_t = [float(c["planning_time_s"]) for c in ctl if c.get("planning_time_s") is not None]
    sim_t = [float(r["sim_time_s"]) for r in ok if r.get("control") and r.get("sim_time_s")]
    frac = [float(r["control"]["planning_time_s"]) / float(r["sim_time_s"]) for r in ok
            if r.get("control") and r.get("sim_time_s")
            and r["control"].get("planning_time_s") is not None]
    return {
        "trials": len(records), "completed": n, "errors": len(records) - n, "failures": k,
        "failure_rate": k / n if n else None, "failure_ci95": [lo, hi] if n else None,
        "overlap": {s: mean_std([float(r["overlap"][s]) for r in held])
                    for s in ("left", "right")},
        "goal_reached": sum(min(r["overlap"].values()) >= 0.99 for r in held),
        "steps": mean_std([float(r.get("executed_steps") or 0) for r in ok]),
        "cost_executed": mean_std([x for r in ok if (x := cost_executed(
            r, (plans or {}).get(r["task"]))) is not None]),
        "final_position_error_mm": {"mean": _mean(pos), "median": _median(pos), "n": len(pos)},
        "final_orientation_error_deg": {"mean": _mean(ang), "median": _median(ang),
                                        "n": len(ang)},
        "replans": mean_std([float(c["replans"]) for c in ctl if "replans" in c]),
        "planning_time_s": {"median": _median(plan_t), "max": max(plan_t) if plan_t else None,
                            "total": sum(plan_t)},
        "sim_time_s": {"median": _median(sim_t)},
        "planning_per_sim_time": {"median": _median(frac), "max": max(frac) if frac else None},
    }


def _mean(xs: list[float]) -> float | None:
    return sum(xs) / len(xs) if xs else None


def recovered(open_recs: list[dict], closed_recs: list[dict]) -> dict[str, int]:
    """Pairs (same task, same trial seed) where open loop failed (dropped or off target):
    how many closed loop held and brought inside the goals."""
    key = {(r["task"], r["trial"]): r for r in closed_recs}
    failed = rec = 0
    for r in open_recs:
        if r.get("status") != "ok":
            continue
        off = r.get("dropped") or min(r["overlap"].values()) < 0.99
        if not off:
            continue
        failed += 1
        c = key.get((r["task"], r["trial"]))
        if c and c.get("status") == "ok" and not c.get("dropped") \
                and min(c["overlap"].values()) >= 0.99:
            rec += 1
    return {"open_failed": failed, "closed_recovered": rec}


def compare_loops(open_recs: list[dict], closed_recs: list[dict], *, open_dir: Path,
                  closed_dir: Path, noise: str, plans: dict[str, Any] | None = None
                  ) -> dict[str, Any]:
    """The comparison document (JSON-ready)."""
    tasks = sorted({r["task"] for r in open_recs} | {r["task"] for r in closed_recs})
    per_task = []
    for t in tasks:
        o = [r for r in open_recs if r["task"] == t]
        c = [r for r in closed_recs if r["task"] == t]
        per_task.append({"task": t, "open": loop_stats(o, plans),
                         "closed": loop_stats(c, plans)})
    return {
        "schema": COMPARE_SCHEMA,
        "noise": noise,
        "open": {"dir": str(open_dir), **loop_stats(open_recs, plans)},
        "closed": {"dir": str(closed_dir), **loop_stats(closed_recs, plans)},
        "recovery": recovered(open_recs, closed_recs),
        "references": {"learned_controller_2025": LEARNED_CONTROLLER,
                       "paper_real_robot_overlap": PAPER_OVERLAP},
        "tasks": per_task,
    }


def _pct(ms: dict[str, Any]) -> str:
    m, s = ms.get("mean"), ms.get("std")
    return "–" if m is None else f"{100 * m:.0f} ± {100 * (s or 0):.0f} %"


def _rate(s: dict[str, Any]) -> str:
    if s["failure_rate"] is None:
        return "–"
    lo, hi = s["failure_ci95"]
    return f"{s['failures']}/{s['completed']} ({100 * lo:.0f}–{100 * hi:.0f} %)"


def _num(x: float | None, fmt: str = "{:.2f}") -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else fmt.format(x)


def markdown(doc: dict[str, Any]) -> str:
    o, c = doc["open"], doc["closed"]
    rows = [
        ("failure rate (95 % interval)", _rate(o), _rate(c)),
        ("overlap left (held trials)", _pct(o["overlap"]["left"]), _pct(c["overlap"]["left"])),
        ("overlap right (held trials)", _pct(o["overlap"]["right"]),
         _pct(c["overlap"]["right"])),
        ("held and inside the goals (≥ 99 %)", f"{o['goal_reached']}/{o['completed']}",
         f"{c['goal_reached']}/{c['completed']}"),
        ("steps executed (mean)", _num(o["steps"]["mean"], "{:.1f}"),
         _num(c["steps"]["mean"], "{:.1f}")),
        ("cost executed (mean)", _num(o["cost_executed"]["mean"], "{:.1f}"),
         _num(c["cost_executed"]["mean"], "{:.1f}")),
        ("final contact position error, mm (median)",
         _num(o["final_position_error_mm"]["median"]),
         _num(c["final_position_error_mm"]["median"])),
        ("final orientation error, deg (median)",
         _num(o["final_orientation_error_deg"]["median"]),
         _num(c["final_orientation_error_deg"]["median"])),
        ("re-plans per trial (mean)", "0", _num(c["replans"]["mean"], "{:.1f}")),
        ("re-planning time per trial, s (median / worst)", "–",
         f"{_num(c['planning_time_s']['median'], '{:.3f}')} / "
         f"{_num(c['planning_time_s']['max'], '{:.3f}')}"),
        ("simulated time per trial, s (median)", "–", _num(c["sim_time_s"]["median"], "{:.1f}")),
        ("re-planning time / simulated time per trial (median / worst)", "–",
         f"{_num(c['planning_per_sim_time']['median'], '{:.4f}')} / "
         f"{_num(c['planning_per_sim_time']['max'], '{:.3f}')}"),
    ]
    rec = doc["recovery"]
    ref = doc["references"]
    out = [
        f"# Open loop against closed loop ({doc['noise']} noise, same trial seeds)", "",
        f"Open loop: `{o['dir']}`; closed loop: `{c['dir']}` (each a full campaign report).", "",
        "| | open loop | closed loop |", "|---|---|---|",
        *[f"| {a} | {b} | {d} |" for a, b, d in rows], "",
        f"Open loop failed (dropped or off target) in {rec['open_failed']} trials; closed loop "
        f"held and reached the goals in {rec['closed_recovered']} of them.", "",
        f"References: a learned variable-friction controller (Yan, Ding, Zhou, Spiers, arXiv "
        f"2503.02738, 2025) reports {ref['learned_controller_2025']['position_mm']} mm / "
        f"{ref['learned_controller_2025']['orientation_deg']}° final contact error; the "
        f"paper's real robot, open loop, about {100 * ref['paper_real_robot_overlap']:.0f} % "
        "goal overlap.", "",
        "Final contact error: the last executed step's worst-finger contact centroid error "
        "and object rotation error against that step's prediction, over the trials that kept "
        "the object.", "",
        "| task | open: failures | closed: failures | open: overlap L / R | "
        "closed: overlap L / R | closed: steps | closed: re-plans |",
        "|---|---|---|---|---|---|---|",
    ]
    for t in doc["tasks"]:
        a, b = t["open"], t["closed"]
        out.append(
            f"| {t['task']} | {_rate(a)} | {_rate(b)} | {_pct(a['overlap']['left'])} / "
            f"{_pct(a['overlap']['right'])} | {_pct(b['overlap']['left'])} / "
            f"{_pct(b['overlap']['right'])} | {_num(b['steps']['mean'], '{:.1f}')} | "
            f"{_num(b['replans']['mean'], '{:.1f}')} |")
    return "\n".join(out) + "\n"


def write_comparison(out: Path, doc: dict[str, Any]) -> dict[str, str]:
    files = {"comparison": str(out / "compare.md"), "comparison_json": str(out / "compare.json")}
    atomic_write_json(out / "compare.json", doc)
    atomic_write_text(out / "compare.md", markdown(doc))
    return files
