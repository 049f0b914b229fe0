"""The campaign page's figures: failure rate with its interval, overlap distribution per task."""

from __future__ import annotations

from typing import Any

from vftwin import palette
from vftwin.campaign.plots import POINTS_BELOW

SIDES = ("left", "right")


def overlap_text(o: dict[str, Any] | None) -> str:
    if not o or o.get("mean") is None:
        return "–"
    return f"{100 * o['mean']:.0f} ± {100 * (o.get('std') or 0):.0f} %"


def failure_figure(summary: dict[str, Any]) -> dict[str, Any]:
    """One bar per task: failure rate (%) with its Wilson 95 % interval, coloured by verdict."""
    rows = summary.get("tasks", [])
    x = [r["task"] for r in rows]
    y = [100 * (r.get("failure_rate") or 0.0) for r in rows]
    ci = [r.get("failure_ci95") or [0.0, 0.0] for r in rows]
    return {
        "data": [{
            "type": "bar", "x": x, "y": y, "name": "failure rate",
            "marker": {"color": [palette.VERDICTS.get(str(r.get("verdict")), palette.EDGE)
                                 for r in rows]},
            "error_y": {"type": "data", "symmetric": False,
                        "array": [max(0.0, 100 * c[1] - v) for c, v in zip(ci, y, strict=True)],
                        "arrayminus": [max(0.0, v - 100 * c[0])
                                       for c, v in zip(ci, y, strict=True)]},
            "text": [f"{r.get('failures')}/{r.get('completed')}" for r in rows],
            "textposition": "outside", "hovertemplate": "%{x}: %{y:.0f} %<extra></extra>",
        }],
        "layout": {"title": {"text": "Failure rate per task (bar colour: verdict), 95 % Wilson "
                             "interval"},
                   "yaxis": {"title": "failure rate (%)", "range": [0, 110]},
                   "margin": {"b": 120}},
    }


def overlap_figure(summary: dict[str, Any], records: list[dict[str, Any]]) -> dict[str, Any]:
    """Goal overlap (%) of the trials that kept the object, per task and finger: every trial as
    a point below POINTS_BELOW trials, a box (with its points) from there on."""
    tasks = [r["task"] for r in summary.get("tasks", [])]
    held = [r for r in records if r.get("status") == "ok" and not r.get("dropped")]
    n_max = max([sum(1 for r in held if r.get("task") == t) for t in tasks] or [0])
    data = []
    for side in SIDES:
        xs, ys = [], []
        for t in tasks:
            vals = [100 * float(r["overlap"][side]) for r in held if r.get("task") == t]
            xs += [t] * len(vals)
            ys += vals
        common = {"x": xs, "y": ys, "name": f"{side} finger", "offsetgroup": side,
                  "marker": {"color": palette.FINGERS[side], "size": 8},
                  "hovertemplate": "%{x}: %{y:.0f} %<extra>" + side + "</extra>"}
        if n_max < POINTS_BELOW:
            data.append({"type": "box", **common, "boxpoints": "all", "jitter": 0.4,
                         "pointpos": 0, "fillcolor": "rgba(0,0,0,0)",
                         "line": {"color": "rgba(0,0,0,0)"}})
        else:
            data.append({"type": "box", **common, "boxpoints": "all", "jitter": 0.3,
                         "pointpos": 0, "boxmean": True})
    return {"data": data, "layout": {
        "title": {"text": "Goal region overlap of the trials that kept the object"
                  + (f" (every trial a point below {POINTS_BELOW} trials)"
                     if 0 < n_max < POINTS_BELOW else "")},
        "boxmode": "group", "yaxis": {"title": "overlap (%)", "range": [-5, 105]},
        "xaxis": {"categoryorder": "array", "categoryarray": tasks,
                  "range": [-0.5, len(tasks) - 0.5]},
        "margin": {"b": 120}}}
