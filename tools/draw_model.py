"""Draw docs/model_hand.png: the hand seen along its normal (d_left, d_right) and a
contacted face seen from the pad (z, the pad rectangle, the contact region, the table).

    python tools/draw_model.py [--out docs/model_hand.png]

Dimensions are the reference hand's (vftwin/data/hands/reference.json) and the square
prism's; the fingers are drawn parallel for clarity (in a real grasp they are at angles).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MM = 1e3  # drawn in mm, labelled in m


def arrow(ax, a, b, text, offset=(0, 0), color="k") -> None:
    ax.annotate("", xy=b, xytext=a, arrowprops={"arrowstyle": "<->", "color": color, "lw": 1})
    mid = ((a[0] + b[0]) / 2 + offset[0], (a[1] + b[1]) / 2 + offset[1])
    ax.text(*mid, text, ha="center", va="center", fontsize=8, color=color,
            bbox={"fc": "white", "ec": "none", "pad": 1})


def hand_view(ax, hand: dict, d_left: float, d_right: float, length: float) -> None:
    wp, fw, lf = (hand[k] * MM for k in ("palm_width", "finger_width", "finger_length"))
    dl, dr, ln = d_left * MM, d_right * MM, length * MM
    ax.add_patch(Rectangle((-8, -6), wp + 16, 6, fc="0.85", ec="k"))
    ax.text(wp / 2, -3, "palm", ha="center", va="center", fontsize=8)
    for x0, joint, name in ((0, 0, "left"), (wp - fw, wp, "right")):
        ax.add_patch(Rectangle((x0, 0), fw, lf, fc="0.93", ec="k"))
        ax.plot([joint], [0], "ko", ms=5)
        ax.text(x0 + fw / 2, lf + 3, f"{name} finger", ha="center", fontsize=8)
    # pads: the finger faces toward the object
    ax.plot([fw, fw], [0, lf], color="tab:red", lw=3)
    ax.plot([wp - fw, wp - fw], [0, lf], color="tab:red", lw=3)
    ax.add_patch(Rectangle((fw, dl), wp - 2 * fw, ln, fc="tab:blue", alpha=0.35, ec="tab:blue"))
    ax.text(wp / 2, dl + ln / 2, "object", ha="center", va="center", fontsize=8)
    arrow(ax, (-4, 0), (-4, dl), "d_left", offset=(-7, 0))
    arrow(ax, (wp + 4, 0), (wp + 4, dr), "d_right", offset=(8, 0))
    arrow(ax, (0, -10), (wp, -10), f"palm width w_p = {hand['palm_width']} m", offset=(0, -3))
    arrow(ax, (wp + 14, 0), (wp + 14, lf), f"L_f = {hand['finger_length']} m", offset=(9, 0))
    ax.annotate("distal", xy=(wp / 2, lf - 5), xytext=(wp / 2, lf - 25), ha="center",
                fontsize=8, arrowprops={"arrowstyle": "->"})
    ax.text(fw + 1, dl - 2, "proximal edge", fontsize=7, va="top")
    ax.set_title("seen along the hand normal\n(joints: dots; pads: red)", fontsize=9)
    ax.set_xlim(-22, wp + 32)
    ax.set_ylim(-18, lf + 8)


def face_view(ax, hand: dict, d: float, z: float, length: float, height: float) -> None:
    lf, hf = hand["finger_length"] * MM, hand["pad_height"] * MM
    ln, h, dm, zm = length * MM, height * MM, d * MM, z * MM
    ax.add_patch(Rectangle((0, -h / 2), ln, h, fc="tab:blue", alpha=0.25, ec="tab:blue"))
    ax.text(ln / 2, -h / 2 + 4, "contacted face", ha="center", fontsize=8, color="tab:blue")
    ax.add_patch(Rectangle((-dm, zm - hf / 2), lf, hf, fc="none", ec="tab:red", lw=1.5))
    ax.text(-dm + 2, zm + hf / 2 + 2, "pad rectangle", fontsize=8, color="tab:red")
    x0, x1 = max(0, -dm), min(ln, lf - dm)
    y0, y1 = max(-h / 2, zm - hf / 2), min(h / 2, zm + hf / 2)
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fc="none", ec="k", hatch="///"))
    ax.text(ln + 3, y1 + 6, "contact region (hatched)\n= pad rectangle ∩ face", fontsize=8)
    ax.text(ln / 2 - 2, -3, "face centre", fontsize=7, ha="right")
    ax.plot([-dm - 5, lf - dm + 5], [-h / 2, -h / 2], "k", lw=2)
    ax.text(lf - dm, -h / 2 - 4, "table", fontsize=8, ha="right")
    ax.plot([ln / 2], [0], "k+", ms=8)
    arrow(ax, (ln / 2 + 6, 0), (ln / 2 + 6, zm), "z", offset=(4, 0))
    arrow(ax, (-dm, zm - hf / 2 - 3), (0, zm - hf / 2 - 3), "d", offset=(0, -3))
    arrow(ax, (-dm - 3, zm - hf / 2), (-dm - 3, zm + hf / 2), "h_f", offset=(-5, 0))
    for c, name in ((hand["move_clearance"], "move"), (hand["pivot_clearance"], "pivot")):
        y = -h / 2 + c * MM
        ax.plot([-dm - 5, lf - dm + 5], [y, y], ":", color="0.4")
        ax.text(lf - dm + 6, y, f"{name}: pad centre\n≥ {c} m above the table", fontsize=7,
                color="0.3", va="center")
    ax.set_title("the left face seen from the left pad\n(horizontal: distal; vertical: "
                 "hand normal)", fontsize=9)
    ax.set_xlim(-dm - 8, lf - dm + 40)
    ax.set_ylim(-h / 2 - 10, h / 2 + 10)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "model_hand.png")
    args = ap.parse_args(argv)
    hand = json.loads((ROOT / "vftwin" / "data" / "hands" / "reference.json").read_text())
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 5), gridspec_kw={"width_ratios": [1, 1.3]})
    hand_view(a, hand, 0.05, 0.05, 0.025)
    face_view(b, hand, 0.05, 0.01, 0.025, 0.08)
    for ax in (a, b):
        ax.set_aspect("equal")
        ax.axis("off")
    fig.suptitle("vftwin's hand model (reference dimensions; lengths in m)", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out, dpi=90)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
