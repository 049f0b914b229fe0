"""The sweep's outputs: sweep.json, table.csv (hand x object), a heatmap per axis (plots/) and
index.html in the views' style (every text through vftwin.view.markup), each cell linking to
the hand's campaign folder."""

from __future__ import annotations

import csv
import io
from collections import defaultdict
from pathlib import Path
from typing import Any

from vftwin.design.axes import Axis
from vftwin.storage import atomic_write_bytes, atomic_write_json, atomic_write_text

TABLE_COLUMNS = ("hand", "object", "tasks", "feasible", "confirmed", "mean_cost", "campaign")


def object_names(doc: dict[str, Any]) -> list[str]:
    names: list[str] = []
    for h in doc["hands"]:
        names += [o for o in h["objects"] if o not in names]
    return names


def table_rows(doc: dict[str, Any], axes: list[Axis]) -> list[dict[str, Any]]:
    rows = []
    for h in doc["hands"]:
        for obj, o in h["objects"].items():
            rows.append({"hand": h["id"], **{a.path: h["values"].get(a.path) for a in axes},
                         "object": obj, "tasks": o["tasks"], "feasible": o["feasible"],
                         "confirmed": o["confirmed"] if doc["settings"]["trials"] else "",
                         "mean_cost": "" if o["mean_cost"] is None else round(o["mean_cost"], 3),
                         "campaign": h["campaign"] or ""})
    return rows


def table_csv(doc: dict[str, Any], axes: list[Axis]) -> str:
    buf = io.StringIO()
    cols = ["hand", *[a.path for a in axes], *TABLE_COLUMNS[1:]]
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    w.writerows(table_rows(doc, axes))
    return buf.getvalue()


def shares(doc: dict[str, Any], axis: Axis, what: str) -> tuple[list[str], list[list[float]]]:
    """Per object (rows) and value of the axis (columns): the share of its tasks `what`
    (feasible, confirmed), pooled over the other axes' values."""
    objs = object_names(doc)
    k: dict[tuple[str, float], list[int]] = defaultdict(lambda: [0, 0])
    for h in doc["hands"]:
        v = h["values"].get(axis.path)
        for o, s in h["objects"].items():
            k[(o, v)][0] += s[what]
            k[(o, v)][1] += s["tasks"]
    grid = [[(k[(o, v)][0] / k[(o, v)][1]) if k[(o, v)][1] else float("nan")
             for v in axis.values] for o in objs]
    return objs, grid


def heatmap_png(doc: dict[str, Any], axis: Axis, what: str) -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    objs, grid = shares(doc, axis, what)
    fig, ax = plt.subplots(figsize=(1.6 + 0.75 * len(axis.values), 0.9 + 0.42 * len(objs)))
    im = ax.imshow(grid, vmin=0.0, vmax=1.0, cmap="viridis", aspect="auto")
    ax.set_xticks(range(len(axis.values)),
                  [f"{v:g}\n({axis.label(i)})" if axis.factors else axis.label(i)
                   for i, v in enumerate(axis.values)], fontsize=7)
    ax.set_yticks(range(len(objs)), objs, fontsize=7)
    ax.set_xlabel(axis.path)
    for i, row in enumerate(grid):
        for j, x in enumerate(row):
            if x == x:  # not NaN
                ax.text(j, i, f"{x:.0%}", ha="center", va="center", fontsize=6,
                        color="white" if x < 0.6 else "black")
    ax.set_title(f"share of tasks {what} over {axis.path}", fontsize=9)
    fig.colorbar(im, ax=ax, fraction=0.04)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120)
    plt.close(fig)
    return buf.getvalue()


def index_html(doc: dict[str, Any], axes: list[Axis], plots: list[str]) -> str:
    from vftwin.view.markup import Html, html, join
    from vftwin.view.page import STYLE, table_html

    trials = doc["settings"]["trials"]
    objs = object_names(doc)
    header = ["object", *[join(html("{}<br>", f"{p} = {v:g}") for p, v in h["values"].items())
                          or Html("base") for h in doc["hands"]]]
    rows = []
    for o in objs:
        cells: list[Any] = [o]
        for h in doc["hands"]:
            s = h["objects"].get(o)
            href = (h["campaign"] or f"{h['hand_file'].rsplit('/', 1)[0]}/campaign") + "/"
            if s is None:
                cells.append("")
                continue
            text = f"{s['feasible']}/{s['tasks']} feasible"
            if trials:
                text += f", {s['confirmed']} confirmed"
            cells.append(html('<a href="{}">{}</a>', href, text))
        rows.append(cells)
    problems = [html("<li>{}: {}</li>", h["id"], h["problem"]) for h in doc["hands"]
                if h.get("problem")]
    s = doc["settings"]
    body = join([
        html("<h1>{}</h1>", f"Hand design sweep of {doc['base_hand']}"),
        html('<p class="note">{} hands x {} tasks; {}; this run took {} s with {} worker(s). '
             "A cell: the tasks of the object the hand plans (feasible) and, with trials, those "
             "whose twin campaign verdict is trust (confirmed); it opens the hand's campaign "
             "folder.</p>", len(doc["hands"]), len(s["tasks"]),
             f"{trials} twin trials per solved task" if trials else "plan only",
             f"{doc['wall_time_s']:.1f}", doc["workers"]),
        table_html(header, rows),
        html("<h2>{}</h2><ul>{}</ul>", "Implausible hands (not planned)", join(problems))
        if problems else Html(""),
        join(html('<h2>{}</h2><img src="{}" alt="{}">', p, p, p) for p in plots),
        html("<h2>{}</h2>", "Per hand and task"),
        join(_hand_details(h) for h in doc["hands"]),
    ])
    return ('<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            + str(html("<title>{}</title><style>{}</style></head><body>\n{}\n</body></html>\n",
                       f"sweep {doc['base_hand']}", Html(STYLE), body)))


def summary_markdown(doc: dict[str, Any]) -> str:
    """Objects (rows) x hands (columns): feasible/tasks, and confirmed with trials."""
    trials = doc["settings"]["trials"]
    names = [", ".join(f"{p} {v:g}" for p, v in h["values"].items()) or "base"
             for h in doc["hands"]]
    what = "feasible (confirmed) of the object's tasks" if trials else "feasible of the tasks"
    lines = [f"# Sweep of {doc['base_hand']}: tasks {what}", "",
             "| object | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for o in object_names(doc):
        cells = []
        for h in doc["hands"]:
            s = h["objects"].get(o)
            cells.append("" if s is None else f"{s['feasible']}/{s['tasks']}"
                         + (f" ({s['confirmed']})" if trials else ""))
        lines.append(f"| {o} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _hand_details(h: dict[str, Any]) -> Any:
    """A closed <details> per hand: each task's status, cost, verdict and reason."""
    from vftwin.view.markup import html
    from vftwin.view.page import table_html

    rows = [[t["task"], t["status"], "" if t["cost"] is None else f"{t['cost']:g}",
             t["verdict"] or "", t["reason"] or ""] for t in h["tasks"]]
    return html('<details id="{}"><summary>{}: {} feasible, {} confirmed</summary>{}'
                "</details>", h["id"], h["id"], h["feasible"], h["confirmed"],
                table_html(["task", "status", "cost", "verdict", "reason"], rows))


def write_outputs(root: Path, doc: dict[str, Any], axes: list[Axis]) -> dict[str, str]:
    plots = []
    for a in axes:
        for what in ("feasible", "confirmed") if doc["settings"]["trials"] else ("feasible",):
            rel = f"plots/{a.path}-{what}.png"
            atomic_write_bytes(root / rel, heatmap_png(doc, a, what))
            plots.append(rel)
    files = {"sweep": "sweep.json", "table": "table.csv", "summary": "summary.md",
             "index": "index.html", "plots": plots}
    atomic_write_text(root / "summary.md", summary_markdown(doc))
    atomic_write_text(root / "table.csv", table_csv(doc, axes))
    atomic_write_text(root / "index.html", index_html(doc, axes, plots))
    atomic_write_json(root / "sweep.json", {**doc, "files": files})
    return files  # type: ignore[return-value]
