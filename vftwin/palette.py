"""One colour scheme for every picture vftwin draws (GIF, PNG, `objects render`, HTML views).

Colours are the Okabe-Ito set (distinguishable with the common colour-vision deficiencies).
Meaning, everywhere:

* start contact regions: vermillion; goal regions: blue;
* the planner's predicted contact region: bluish green; the twin's measured contact: purple;
* a pad at high friction: amber; at low friction: sky blue;
* the left finger / right finger in plots: dark blue / orange-brown.
"""

from __future__ import annotations

START = "#D55E00"
GOAL = "#0072B2"
PREDICTED = "#009E73"
MEASURED = "#CC79A7"
PAD_HIGH = "#E69F00"
PAD_LOW = "#56B4E9"
BODY = "#DAD6CC"  # the object
EDGE = "#333333"
DROPPED = "#C00000"
OK = "#009E73"
FINGERS = {"left": "#1B3A8C", "right": "#A6611A"}
VERDICTS = {"trust": OK, "check": PAD_HIGH, "avoid": DROPPED}

PAD_STATE = {"high": PAD_HIGH, "low": PAD_LOW}
LEGEND = {
    "start contact": START,
    "goal region": GOAL,
    "predicted contact": PREDICTED,
    "measured contact": MEASURED,
    "pad high friction": PAD_HIGH,
    "pad low friction": PAD_LOW,
}


def rgb(colour: str) -> tuple[int, int, int]:
    """'#RRGGBB' as 0-255 integers."""
    h = colour.lstrip("#")
    if len(h) != 6:
        raise ValueError(f"colour must be '#RRGGBB', got {colour!r}")
    return int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16)


def rgba(colour: str, alpha: float = 1.0) -> tuple[int, int, int, int]:
    """'#RRGGBB' with an opacity 0..1 as 0-255 integers (PIL)."""
    return (*rgb(colour), int(round(255 * alpha)))


def rgb01(colour: str, alpha: float = 1.0) -> tuple[float, float, float, float]:
    """'#RRGGBB' as 0..1 floats with alpha (PyBullet, matplotlib)."""
    r, g, b = rgb(colour)
    return r / 255, g / 255, b / 255, alpha


def css(colour: str, alpha: float = 1.0) -> str:
    """'rgba(r,g,b,a)' for HTML / plotly."""
    r, g, b = rgb(colour)
    return f"rgba({r},{g},{b},{alpha:g})"


def pad(state: str | None) -> str:
    """The colour of a pad in friction state `state` ('high' or 'low')."""
    return PAD_STATE.get(str(state), EDGE)
