"""The report's figures (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vftwin import palette

SIDES = (("left", palette.FINGERS["left"]), ("right", palette.FINGERS["right"]))
POINTS_BELOW = 8  # trials: fewer than this are drawn as points (a box of 1-3 values is a line)


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _label(name: str) -> str:
    return name.replace("_", "\n", 1).replace("_", " ")


def overlap_plot(records: list[dict], objects: list[str], path: Path) -> None:
    """Goal-region overlap (%) per object, left and right finger side by side (paper's figure).

    Over the trials that did not drop the object; the count is written under each object.
    Fewer than POINTS_BELOW trials are drawn as points and their mean, more as a box.
    """
    plt = _plt()
    fig = overlap_figure(records, objects)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def overlap_figure(records: list[dict], objects: list[str]) -> Any:
    """The matplotlib figure of `overlap_plot`."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(max(6.0, 1.4 * len(objects) + 2), 4.2))
    held = [r for r in records if r.get("status") == "ok" and not r.get("dropped")]
    for k, (side, colour) in enumerate(SIDES):
        data = [
            [100.0 * float(r["overlap"][side]) for r in held if r["object"] == o] for o in objects
        ]
        pos = [i + (k - 0.5) * 0.36 for i in range(len(objects))]
        filled = [(p, d) for p, d in zip(pos, data, strict=True) if d]
        boxes = [(p, d) for p, d in filled if len(d) >= POINTS_BELOW]
        if boxes:
            bp = ax.boxplot(
                [d for _, d in boxes],
                positions=[p for p, _ in boxes],
                widths=0.3,
                patch_artist=True,
                showmeans=True,
                manage_ticks=False,
            )
            for box in bp["boxes"]:
                box.set(facecolor=colour, alpha=0.55)
        for p, d in filled:
            if len(d) >= POINTS_BELOW:
                continue
            # spread the points sideways (deterministic) so equal values stay countable
            off = [0.0] if len(d) == 1 else [-0.1 + 0.2 * i / (len(d) - 1) for i in range(len(d))]
            ax.scatter([p + o for o in off], d, s=28, color=colour, alpha=0.85, zorder=3,
                       edgecolors="white", linewidths=0.5)
            ax.plot([p - 0.14, p + 0.14], [sum(d) / len(d)] * 2, color=colour, lw=2, zorder=2)
        ax.plot([], [], color=colour, lw=8, alpha=0.55, label=f"{side} finger")
    counts = [sum(r["object"] == o for r in held) for o in objects]
    ax.set_xticks(range(len(objects)))
    ax.set_xticklabels([f"{_label(o)}\n(n={c})" for o, c in zip(objects, counts, strict=True)])
    ax.set_ylabel("goal region overlap (%)")
    ax.set_ylim(-5, 122)  # the band above 100 % holds the legend
    ax.set_yticks(range(0, 101, 20))
    ax.grid(axis="y", alpha=0.3)
    ax.legend(loc="upper right", ncol=2)
    few = any(0 < c < POINTS_BELOW for c in counts)
    ax.set_title("Goal region overlap of the trials that kept the object"
                 + (f"\n(points and their mean where n < {POINTS_BELOW})" if few else ""))
    fig.tight_layout()
    return fig


def failure_plot(rows: list[dict[str, Any]], key: str, path: Path, title: str) -> None:
    """Failure rate (%) with its Wilson 95 % interval, one bar per row (object or task)."""
    plt = _plt()
    names = [str(r[key]) for r in rows]
    rate = [100.0 * (r["failure_rate"] or 0.0) for r in rows]
    ci = [r["failure_ci95"] or [0.0, 0.0] for r in rows]
    lo = [max(0.0, rt - 100.0 * c[0]) if r["failure_ci95"] else 0.0
          for rt, c, r in zip(rate, ci, rows, strict=True)]  # fmt: skip
    hi = [max(0.0, 100.0 * c[1] - rt) if r["failure_ci95"] else 0.0
          for rt, c, r in zip(rate, ci, rows, strict=True)]  # fmt: skip
    fig, ax = plt.subplots(figsize=(max(6.0, 0.45 * len(rows) + 2.5), 4.2))
    colours = [palette.DROPPED if r["failures"] else palette.OK for r in rows]
    ax.bar(range(len(rows)), rate, yerr=[lo, hi], capsize=3, color=colours, alpha=0.8)
    for i, r in enumerate(rows):
        ax.text(i, 102, f"{r['failures']}/{r['completed']}", ha="center", fontsize=7)
    ax.set_xticks(range(len(rows)))
    rot = 45 if key == "task" or len(rows) > 8 else 0
    labels = [n if rot else _label(n) for n in names]
    ax.set_xticklabels(labels, rotation=rot, ha="right" if rot else "center", fontsize=8)
    ax.set_ylabel("failure rate (%), 95 % Wilson CI")
    ax.set_ylim(0, 108)
    ax.grid(axis="y", alpha=0.3)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
