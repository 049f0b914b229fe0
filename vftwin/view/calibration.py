"""A calibration's DIR/report.html (`vftwin calibrate`, vftwin/robot): in the viewer's style
(vftwin.view.page), every text escaped by construction (vftwin.view.markup).

Per object: the robot's drop rate with its Wilson 95 % interval beside the twin's (base
profile, fitted, leave one object out), each with the Wilson interval of the twin's own
trials and the predictive interval of the robot's count; a figure of the same; the study's
history (log-likelihood and values per trial)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vftwin.campaign.stats import wilson_interval
from vftwin.view import page
from vftwin.view.markup import Html, escape, html, join

SERIES = (("default", "base profile", "#999999"), ("fitted", "fitted", "#1f77b4"),
          ("loo", "leave one out", "#d62728"))  # fmt: skip


def _rate(k: int, n: int) -> str:
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} = {100 * k / n:.0f} % (95 % {100 * lo:.0f}–{100 * hi:.0f} %)" if n else "–"


def _twin_cell(p: dict[str, Any] | None) -> Html:
    if p is None:
        return escape("–")
    mark = "inside" if p["inside"] else "outside"
    return html(
        '{}<br><span class="note">robot\'s count PI {}–{} ({}); overlap {}</span>',
        _rate(p["twin_dropped"], p["twin_trials"]),
        p["pi95"][0],
        p["pi95"][1],
        mark,
        "–" if p["overlap"] is None else f"{100 * p['overlap']:.0f} %",
    )


def _rates_figure(fit: dict[str, Any]) -> dict[str, Any]:
    objs = list(fit["robot"])
    data = []

    def trace(name: str, colour: str, ks: list[int], ns: list[int], dx: float) -> None:
        ys = [k / n if n else None for k, n in zip(ks, ns, strict=True)]
        ci = [wilson_interval(k, n) for k, n in zip(ks, ns, strict=True)]
        data.append(
            {
                "type": "scatter",
                "mode": "markers",
                "name": str(escape(name)),
                "x": [i + dx for i in range(len(objs))],
                "y": ys,
                "marker": {"color": colour, "size": 9},
                "error_y": {
                    "type": "data",
                    "symmetric": False,
                    "array": [
                        hi - y if y is not None else 0 for (_, hi), y in zip(ci, ys, strict=True)
                    ],
                    "arrayminus": [
                        y - lo if y is not None else 0 for (lo, _), y in zip(ci, ys, strict=True)
                    ],
                },
            }
        )

    r = fit["robot"]
    trace("robot", "#000000", [r[o]["dropped"] for o in objs], [r[o]["trials"] for o in objs], -0.2)
    for i, (key, label, colour) in enumerate(SERIES):
        preds = fit.get(key) or {}
        if not preds:
            continue
        trace(
            f"twin, {label}",
            colour,
            [preds[o]["twin_dropped"] if o in preds else 0 for o in objs],
            [preds[o]["twin_trials"] if o in preds else 0 for o in objs],
            -0.1 + 0.1 * i,
        )
    return {
        "data": data,
        "layout": {
            "title": {"text": "Drop rate per object, Wilson 95 % intervals"},
            "xaxis": {
                "tickvals": list(range(len(objs))),
                "ticktext": [str(escape(o)) for o in objs],
            },
            "yaxis": {"title": {"text": "drop rate"}, "range": [-0.02, 1.02]},
            "height": 480,
        },
    }


def _history_figure(fit: dict[str, Any], hist: list[dict[str, Any]]) -> dict[str, Any]:
    best = []
    top = None
    for h in hist:
        top = h["loglik"] if top is None else max(top, h["loglik"])
        best.append(top)
    text = [
        str(escape(", ".join(f"{p} {h['values'][p]:.4g}" for p in fit["params"]))) for h in hist
    ]
    return {
        "data": [
            {
                "type": "scatter",
                "mode": "markers",
                "name": "trial",
                "x": [h["number"] for h in hist],
                "y": [h["loglik"] for h in hist],
                "text": text,
            },
            {
                "type": "scatter",
                "mode": "lines",
                "name": "best so far",
                "x": [h["number"] for h in hist],
                "y": best,
            },
        ],
        "layout": {
            "title": {"text": "Study history"},
            "height": 380,
            "xaxis": {"title": {"text": "study trial"}},
            "yaxis": {"title": {"text": "log-likelihood"}},
        },
    }


def body(fit: dict[str, Any], meta: dict[str, Any]) -> Html:
    objs = list(fit["robot"])
    r = fit["robot"]
    rows = [
        [
            o,
            _rate(r[o]["dropped"], r[o]["trials"]),
            *(_twin_cell((fit.get(key) or {}).get(o)) for key, _, _ in SERIES),
        ]
        for o in objs
    ]
    params = [
        [
            p,
            f"{v['value']:.4g} {v['unit']}",
            f"{v['ci95'][0]:.4g}–{v['ci95'][1]:.4g}"
            + (" (reaches a bound)" if v["at_bound"] else ""),
            f"{v['range'][0]:g}–{v['range'][1]:g}",
            v["meaning"],
        ]
        for p, v in fit["params"].items()
    ]
    hist = meta.get("history") or []
    history = [
        [
            str(h["number"]) + (" (base)" if h["base"] else ""),
            *(f"{h['values'][p]:.4g}" for p in fit["params"]),
            f"{h['loglik']:.2f}",
        ]
        for h in hist
    ]
    loo = (
        "refitted, a study per object without it"
        if fit.get("loo_refit")
        else "selected among the study's trials (not refitted)"
    )
    return join(
        [
            html("<h1>Twin calibration against robot trials</h1>"),
            html(
                '<p class="note">Robot trials {}; base profile {}; {} study trials of {} twin '
                "trial(s) per plan; arm {}; seed {}. Leave one object out: {}.</p>",
                meta["records"],
                meta["base"],
                fit["trials"],
                meta["trials_per_plan"],
                meta["arm"],
                meta["seed"],
                loo,
            ),
            html("<h2>Fitted values</h2>"),
            page.table_html(["Parameter", "Fitted", "95 % interval", "Range", "Meaning"], params),
            html("<h2>Per object: robot against twin</h2>"),
            html(
                '<p class="note">Rates with Wilson 95 % intervals (robot: its trials; twin: its '
                "own trials); PI: the 95 % predictive interval of the robot's drop count. "
                "Leave one object out: inside for {} of {} objects.</p>",
                fit["loo_inside"],
                len(fit["loo"]),
            ),
            page.table_html(["Object", "Robot", *(label for _, label, _ in SERIES)], rows),
            html('<div id="rates" class="fig" style="height:480px"></div>'),
            html("<h2>Study history</h2>"),
            html('<div id="history" class="fig" style="height:380px"></div>'),
            page.table_html(["Trial", *fit["params"], "log-likelihood"], history),
        ]
    )


def write_html(path: Path, fit: dict[str, Any], meta: dict[str, Any]) -> Path:
    figures = {
        "rates": _rates_figure(fit),
        "history": _history_figure(fit, meta.get("history") or []),
    }
    return page.write(path, "vftwin calibration", body(fit, meta), figures)
