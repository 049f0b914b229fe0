"""Per object and primitive family: the model's verdicts against the twin's outcomes."""

from __future__ import annotations

import statistics
from collections import Counter
from typing import Any

from vftwin.atlas.classify import KINDS
from vftwin.campaign.stats import wilson_interval


def _share(k: int, n: int) -> float | None:
    return round(k / n, 4) if n else None


def _interval(k: int, n: int) -> list[float] | None:
    """The 95 % Wilson interval of the share k / n (None for no sample): five samples that
    all succeed say only that the share is above 57 %."""
    return [round(x, 4) for x in wilson_interval(k, n)] if n else None


def _median(xs: list[float]) -> float | None:
    return round(float(statistics.median(xs)), 3) if xs else None


def summarise(samples: list[dict[str, Any]]) -> dict[str, Any]:
    """The counts of one group of sample records (see `run.run_sample`)."""
    ran = [s for s in samples if s["outcome"] is not None]
    feas = [s for s in ran if s["model_feasible"]]
    infeas = [s for s in ran if not s["model_feasible"]]
    ok = [s for s in ran if s["outcome"]["twin"] == "success"]
    out: dict[str, Any] = {
        "samples": len(samples),
        "not_executable": len(samples) - len(ran),
        "not_executable_model_feasible": sum(1 for s in samples
                                             if s["outcome"] is None and s["model_feasible"]),
        "model_feasible": len(feas),
        "model_infeasible": len(infeas),
    }
    for name, grp in (("feasible", feas), ("infeasible", infeas)):
        good = [s for s in grp if s["outcome"]["twin"] == "success"]
        kinds = Counter(s["outcome"]["kind"] for s in grp if s["outcome"]["kind"])
        out[f"{name}_success"] = len(good)
        out[f"{name}_success_share"] = _share(len(good), len(grp))
        out[f"{name}_success_interval"] = _interval(len(good), len(grp))
        out[f"{name}_failures"] = {k: kinds[k] for k in KINDS if kinds[k]}
    errs = [s["outcome"]["errors"] for s in ok]
    out["median_landing_error"] = {
        "d_mm": _median([e["d_mm"] for e in errs]),
        "z_mm": _median([e["z_mm"] for e in errs]),
        "deg": _median([e["deg"] for e in errs]),
    }
    return out


def by_family(samples: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    fams = sorted({s["family"] for s in samples})
    out = {f: summarise([s for s in samples if s["family"] == f]) for f in fams}
    out["all"] = summarise(samples)
    return out


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.0f}%"


def _ci(x: list[float] | None) -> str:
    return "-" if x is None else f"{100 * x[0]:.0f}-{100 * x[1]:.0f}"


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.1f}"


def _kinds(d: dict[str, int]) -> str:
    return ", ".join(f"{k} {v}" for k, v in d.items()) or "-"


def table(doc: dict[str, Any]) -> str:
    """The printed atlas: one block per object, one row per family."""
    lines = []
    head = (f"{'family':8s} {'n':>3s} {'feas':>4s} {'ok':>5s} {'95% CI':>7s} {'infeas':>6s} "
            f"{'ok':>5s} {'d mm':>5s} {'z mm':>5s} {'deg':>5s}  "
            "failures (model feasible | infeasible)")
    for name, rec in doc["objects"].items():
        lines.append(f"{name}  ({rec['seconds']:.0f} s, {len(rec['samples'])} samples)")
        lines.append(head)
        for fam, s in rec["families"].items():
            m = s["median_landing_error"]
            lines.append(
                f"{fam:8s} {s['samples']:3d} {s['model_feasible']:4d} "
                f"{_pct(s['feasible_success_share']):>5s} "
                f"{_ci(s.get('feasible_success_interval')):>7s} {s['model_infeasible']:6d} "
                f"{_pct(s['infeasible_success_share']):>5s} {_num(m['d_mm']):>5s} "
                f"{_num(m['z_mm']):>5s} {_num(m['deg']):>5s}  "
                f"{_kinds(s['feasible_failures'])} | {_kinds(s['infeasible_failures'])}"
                + (f"; not executable {s['not_executable']} (model feasible "
                   f"{s['not_executable_model_feasible']})" if s["not_executable"] else ""))
        lines.append("")
    lines.append("ok = share that succeeds in the twin (95% CI: its Wilson interval, %); d, z, "
                 "deg = median landing errors of the successes")
    return "\n".join(lines)


def by_class(doc: dict[str, Any], classes: dict[str, str]) -> dict[str, dict[str, Any]]:
    """The per-family summary of every object class (`classes`: object name -> class) pooled
    over its objects, and of all objects pooled ("all")."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for name, rec in doc["objects"].items():
        groups.setdefault(classes.get(name, "other"), []).extend(rec["samples"])
    out = {c: by_family(groups[c]) for c in sorted(groups)}
    out["all"] = by_family([s for g in groups.values() for s in g])
    return out


def class_table(summary: dict[str, dict[str, Any]]) -> str:
    """Model-feasible primitives that succeed in the twin, per object class (rows) and
    primitive family (columns): successes / model feasible, share and Wilson interval."""
    fams = sorted({f for rec in summary.values() for f in rec if f != "all"}) + ["all"]
    lines = ["model-feasible primitives that succeed in the twin (ok/feasible share "
             "[95% Wilson CI]), per object class and primitive family"]
    lines.append(f"{'class':18s} " + " ".join(f"{f:>22s}" for f in fams))
    for cls, rec in summary.items():
        cells = []
        for f in fams:
            s = rec.get(f)
            if s is None or not s["model_feasible"]:
                cells.append(f"{'-':>22s}")
                continue
            cells.append(f"{s['feasible_success']:>3d}/{s['model_feasible']:<3d} "
                         f"{_pct(s['feasible_success_share']):>4s} "
                         f"[{_ci(s['feasible_success_interval'])}]".rjust(22))
        lines.append(f"{cls:18s} " + " ".join(cells))
    return "\n".join(lines)
