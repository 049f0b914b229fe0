"""Issue 34: GIF frames show the predicted contact of the step being run (outlined, the
palette's PREDICTED) and the pads' measured contact (filled, MEASURED over the object)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tests.view.conftest import PLAN_TASK


def _shares(frame: np.ndarray) -> tuple[float, float]:
    """Shares of the scene's pixels that are the predicted outline's green and the measured
    fill's pink (MEASURED at 0.6 over the grey object): neither the grey object, the blue
    goals, the orange or light-blue pads nor the fingers' blue and brown are either."""
    px = frame.astype(int)
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    green = (g > r + 60) & (g > b + 20)
    pink = (r > g + 25) & (b > g + 10)
    return float(green.mean()), float(pink.mean())


def test_frames_show_predicted_and_measured_contacts(tmp_path: Path) -> None:
    from PIL import Image

    from vftwin.planner.api import plan as make_plan
    from vftwin.twin import render
    from vftwin.twin.trial import run_trial

    p = make_plan(PLAN_TASK, time_limit=60)
    shares = {}
    for name, predicted in (("with", render.plan_snapshots(p)), ("without", [])):
        rec = render.Recorder(gif_path=tmp_path / f"{name}.gif", goals=list(p.goals),
                              every_s=1.0, predicted=predicted)
        res = run_trial(p, arm="floating", recorder=rec, progress=rec.chain(None))
        assert not res["dropped"]
        gif = Image.open(tmp_path / f"{name}.gif")
        h = render.Camera().height
        got = []
        for k in range(gif.n_frames):
            gif.seek(k)
            got.append(_shares(np.asarray(gif.convert("RGB"))[:h]))
        shares[name] = got
    # every frame shows the prediction; once the pads touch (the first frames show them
    # closing), every frame shows the measured contact; the outline is the prediction's
    pinks = [pink > 1e-4 for _, pink in shares["with"]]
    assert len(pinks) >= 4 and all(pinks[pinks.index(True):]), shares["with"]
    assert all(green > 1e-4 for green, _ in shares["with"]), shares["with"]
    assert all(green < 1e-5 for green, _ in shares["without"]), shares["without"]
