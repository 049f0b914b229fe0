"""The step-by-step figure of a plan (and of a twin trial of it): one animation frame per step.

Frame 0 is the start grasp, frame k the state after step k (1-based, as the captions say). A
frame redraws the pads (outlined in their friction state's colour), the predicted contact
regions and, for a trial, the measured ones; its caption says the primitive, the pads' friction
states, the fingers' control modes, the predicted goal overlap and, for a trial, the errors.
"""

from __future__ import annotations

from typing import Any

from vftwin import palette
from vftwin.model.objects import ObjectModel
from vftwin.view import scene
from vftwin.view.markup import Html, html, join

SIDES = ("left", "right")


def _pct(x: Any) -> str:
    return "–" if x is None else f"{100 * float(x):.0f} %"


def _pct1(x: Any) -> str:
    """A probability as a percentage with one decimal (a step's 99.6 %), – when absent."""
    return "–" if x is None else f"{100 * float(x):.1f} %"


def _num(x: Any, fmt: str = "{:.2f}") -> str:
    return "–" if x is None else fmt.format(float(x))


def _lr(d: dict[str, Any] | None, key: str | None = None) -> str:
    d = d or {}
    vals = [d.get(s) if key is None else (d.get(s) or {}).get(key) for s in SIDES]
    a, b = ("–" if v is None else v for v in vals)
    return f"L {a} / R {b}"


def drop_frame(trial: dict[str, Any] | None) -> int | None:
    """The frame at which the twin dropped the object (0 = at the start grasp), or None."""
    if not trial or not trial.get("dropped") or trial.get("drop_step") is None:
        return None
    return int(trial["drop_step"]) + 1


def _measured(trial: dict[str, Any] | None, k: int) -> dict[str, Any] | None:
    if trial is None:
        return None
    if k == 0:
        rec = trial.get("start")
    else:
        rec = next((s for s in trial.get("steps", []) if int(s["index"]) == k - 1), None)
    return rec


def step_rows(plan: dict[str, Any], trial: dict[str, Any] | None) -> list[dict[str, Any]]:
    """Per frame: what the caption and the step table show."""
    steps = plan.get("steps", [])
    snaps = [plan["start"]] + [s["after"] for s in steps]
    drop = drop_frame(trial)
    rows = []
    for k, snap in enumerate(snaps):
        st = steps[k - 1] if k else {}
        row: dict[str, Any] = {
            "k": k, "n": len(steps), "snapshot": snap,
            "primitive": st.get("primitive", "start grasp"),
            "pads": st.get("pads") or {"left": "high", "right": "high"},
            "control": st.get("control") or {"left": "position", "right": "position"},
            "predicted_overlap": snap.get("overlap") or {},
            # the success model's p that this step holds the object (vftwin/risk)
            "predicted_success": st.get("predicted_success"),
        }
        rec = _measured(trial, k)
        if trial is not None:
            row["executed"] = rec is not None
            row["compare"] = rec
            row["dropped_here"] = drop == k
        rows.append(row)
    return rows


def caption(row: dict[str, Any], trial: dict[str, Any] | None) -> Html:
    """The frame's caption, in plotly's text markup (every value from the files escaped)."""
    k, n = row["k"], row["n"]
    head = (html("<b>step {} of {}</b>: {}", k, n, row["primitive"]) if k
            else html("<b>start grasp</b> ({} steps)", n))
    pads = row["pads"]
    pad_txt = join((html('{} <span style="color:{}">&#9632;</span> {}', s[0].upper(),
                         palette.pad(pads.get(s)), pads.get(s, "?")) for s in SIDES), " / ")
    lines = [head, html("pads: {} friction", pad_txt),
             html("control: {}", _lr(row["control"])),
             html("predicted goal overlap: L {} / R {}",
                  _pct(row["predicted_overlap"].get("left")),
                  _pct(row["predicted_overlap"].get("right")))]
    if k and row.get("predicted_success") is not None:
        lines.append(html("predicted success of this step: {}",
                          _pct1(row["predicted_success"])))
    if trial is not None:
        rec = row.get("compare")
        if rec is None:
            lines.append(html('<span style="color:{}">not executed: the object was '
                              "dropped</span>", palette.DROPPED))
        else:
            f = rec.get("fingers", {})
            lines.append(html("measured goal overlap: L {} / R {}",
                              _pct(f.get("left", {}).get("overlap")),
                              _pct(f.get("right", {}).get("overlap"))))
            lines.append(html("centroid error {} mm, rotation error {} deg, IoU {}{}",
                              _num(rec.get("centroid_error_mm")),
                              _num(rec.get("rotation_error_deg")),
                              _num(rec.get("iou"), "{:.3f}"),
                              "" if rec.get("face_match", True) else ", FACE MISMATCH"))
        if row.get("dropped_here"):
            lines.append(html('<b style="color:{}">DROPPED at step {}: {}</b>', palette.DROPPED,
                              k, trial.get("drop_reason") or ""))
    return join(lines, "<br>")


def _frame_traces(obj: ObjectModel, row: dict[str, Any], hand: dict[str, Any],
                  trial: dict[str, Any] | None) -> list[dict[str, Any]]:
    snap = row["snapshot"]
    out = []
    for side in SIDES:
        rect = scene.pad_rectangle(obj, snap, side, float(hand["finger_length"]),
                                   float(hand["pad_height"]))
        state = row["pads"].get(side)
        tr = scene.outline([rect], palette.pad(state), f"{side} pad", width=7, legend=False)
        tr["hoverinfo"] = "text"
        tr["text"] = html("{} pad: {} friction, {} control", side, state,
                          row["control"].get(side))
        out.append(tr)
    pred = [scene.face_polygon_3d(obj, c["face"], c.get("polygon", []), 2 * scene.LIFT)
            for c in (snap.get("contact") or {}).values()]
    out.append(scene.polygon_mesh(pred, palette.PREDICTED, "predicted contact", opacity=0.75))
    if trial is not None:
        meas = []
        rec = row.get("compare")
        fingers = ((rec or {}).get("measured") or {}).get("fingers", {})
        for f in fingers.values():
            if f.get("face") is not None and f.get("footprint"):
                meas.append(scene.face_polygon_3d(obj, f["face"], f["footprint"],
                                                  2.5 * scene.LIFT))
        # an outline, so that the predicted region under it stays visible
        m = scene.outline(meas, palette.MEASURED, "measured contact", width=6)
        if not meas:  # keep the trace (and its legend entry) with nothing drawn
            m.update({"x": [None], "y": [None], "z": [None]})
        out.append(m)
    return out


def _annotation(text: str) -> dict[str, Any]:
    return {"text": text, "xref": "paper", "yref": "paper", "x": 0.0, "y": 1.0,
            "xanchor": "left", "yanchor": "top", "align": "left", "showarrow": False,
            "bgcolor": "rgba(255,255,255,0.85)", "bordercolor": "#999", "borderwidth": 1,
            "font": {"size": 13}}


def _legend_keys() -> list[dict[str, Any]]:
    """Legend entries for the pads' friction states (the pads change colour per step)."""
    return [{"type": "scatter3d", "mode": "lines", "x": [None], "y": [None], "z": [None],
             "name": f"pad, {s} friction", "line": {"color": palette.pad(s), "width": 7},
             "hoverinfo": "skip"} for s in ("high", "low")]


def steps_figure(obj: ObjectModel, plan: dict[str, Any], trial: dict[str, Any] | None = None,
                 title: str = "") -> dict[str, Any]:
    """Plotly figure dict with one frame per step and a slider and play button through them."""
    rows = step_rows(plan, trial)
    hand = plan["hand_spec"]
    goals = [str(g) for g in plan.get("goals", [])]
    static = scene.object_traces(obj) + scene.region_traces(obj, goals, []) + _legend_keys()
    static = [t for t in static if t["name"] != "start contact"]
    first = _frame_traces(obj, rows[0], hand, trial)
    dyn = list(range(len(static), len(static) + len(first)))
    frames = []
    for row in rows:
        frames.append({"name": str(row["k"]), "data": _frame_traces(obj, row, hand, trial),
                       "traces": dyn,
                       "layout": {"annotations": [_annotation(caption(row, trial))]}})
    anim = {"mode": "immediate", "frame": {"duration": 0, "redraw": True},
            "transition": {"duration": 0}}
    slider = {
        "active": 0, "currentvalue": {"prefix": "step: ", "font": {"size": 14}},
        "pad": {"t": 10, "b": 10}, "len": 0.9, "x": 0.08,
        "steps": [{"label": "start" if r["k"] == 0 else str(r["k"]), "method": "animate",
                   "args": [[str(r["k"])], anim]} for r in rows],
    }
    play = {
        "type": "buttons", "direction": "left", "x": 0.0, "y": 0.0, "xanchor": "left",
        "yanchor": "top", "pad": {"t": 40},
        "buttons": [
            {"label": "&#9654; play", "method": "animate",
             "args": [None, {"frame": {"duration": 900, "redraw": True}, "fromcurrent": True,
                             "transition": {"duration": 0}}]},
            {"label": "&#10074;&#10074; pause", "method": "animate",
             "args": [[None], {"frame": {"duration": 0, "redraw": False}, "mode": "immediate"}]},
        ],
    }
    layout = {
        "title": {"text": title, "x": 0.5}, "scene": scene.scene_layout(obj),
        "margin": {"l": 0, "r": 0, "t": 40, "b": 0}, "sliders": [slider], "updatemenus": [play],
        "legend": {"x": 1.0, "xanchor": "right", "y": 1.0, "bgcolor": "rgba(255,255,255,0.8)"},
        "annotations": [_annotation(caption(rows[0], trial))], "uirevision": "keep",
    }
    return {"data": static + first, "layout": layout, "frames": frames}


def step_table(plan: dict[str, Any], trial: dict[str, Any] | None
               ) -> tuple[list[str], list[list[str]]]:
    """(header, rows) of the per-step table under the figure."""
    header = ["step", "primitive", "pads L / R", "control L / R", "predicted overlap L / R",
              "predicted success"]
    if trial is not None:
        header += ["measured overlap L / R", "faces", "centroid error (mm)",
                   "rotation error (deg)", "IoU", "d error L / R (mm)"]
    out = []
    for r in step_rows(plan, trial):
        po = r["predicted_overlap"]
        cells = ["start" if r["k"] == 0 else str(r["k"]), r["primitive"],
                 f"{r['pads'].get('left')} / {r['pads'].get('right')}",
                 f"{r['control'].get('left')} / {r['control'].get('right')}",
                 f"{_pct(po.get('left'))} / {_pct(po.get('right'))}",
                 "" if r["k"] == 0 else _pct1(r.get("predicted_success"))]
        if trial is not None:
            rec = r.get("compare")
            if rec is None:
                cells += ["not executed"] + [""] * 5
            else:
                f = rec.get("fingers", {})
                fl, fr = f.get("left", {}), f.get("right", {})
                cells += [f"{_pct(fl.get('overlap'))} / {_pct(fr.get('overlap'))}",
                          "match" if rec.get("face_match", True) else "MISMATCH",
                          _num(rec.get("centroid_error_mm")),
                          _num(rec.get("rotation_error_deg")), _num(rec.get("iou"), "{:.3f}"),
                          f"{_num(fl.get('d_error_mm'))} / {_num(fr.get('d_error_mm'))}"]
            if r.get("dropped_here"):
                cells[1] += f" — DROPPED at step {r['k']}"
        out.append(cells)
    return header, out
