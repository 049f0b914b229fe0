"""The views without a browser: one palette everywhere, pages that need no network, step
frames, bad input, the pictures' captions and drop label, campaign plots with few trials."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from vftwin import palette

from .conftest import DROP_TASK, PLAN_TASK, SLIPPERY, cli


@pytest.fixture(scope="module")
def plan() -> dict:
    from vftwin.planner.api import plan as make_plan

    return make_plan(PLAN_TASK, time_limit=60, model="reference").to_json()  # what views read


def test_one_palette_in_every_picture():
    from matplotlib.colors import to_hex

    from vftwin.authoring import render as authoring
    from vftwin.campaign import plots
    from vftwin.twin import render as twin

    assert (authoring.START_COLOUR, authoring.GOAL_COLOUR) == (palette.START, palette.GOAL)
    assert to_hex(authoring.BODY_COLOUR) == palette.BODY.lower()
    assert twin.GOAL_RGBA[:3] == palette.rgb(palette.GOAL)
    assert twin.CONTACT_RGBA[:3] == palette.rgb(palette.MEASURED)
    assert dict(plots.SIDES) == palette.FINGERS
    # starts, goals, predicted and measured contacts, and the two pad states all differ
    assert len({palette.LEGEND[k] for k in palette.LEGEND}) == len(palette.LEGEND)


def test_page_is_self_contained_and_uses_the_palette(plan):
    from vftwin.view import build, page

    title, body, figs = build.plan_page(plan)
    html = page.render(title, body, figs)
    tags = re.findall(r"<(?:script|link|img|iframe|source)\b[^>]*>", html)
    assert tags and not [t for t in tags if re.search(r"\b(src|href)=", t)], tags
    assert "Plotly.newPlot" in html and "plotly.js v" in html.lower()  # inlined, not fetched
    fig = figs["fig-plan"]
    assert len(fig["frames"]) == len(plan["steps"]) + 1
    colours = json.dumps(fig)
    for c in (palette.GOAL, palette.PREDICTED, palette.PAD_HIGH):
        assert c in colours
    pads = [s["pads"]["left"] for s in plan["steps"]]
    drawn = [f["data"][0]["line"]["color"] for f in fig["frames"][1:]]
    assert drawn == [palette.pad(p) for p in pads]


def test_trial_frames_mark_the_drop_and_what_was_not_executed(plan):
    from vftwin.view import steps

    trial = {"dropped": True, "drop_step": 1, "drop_reason": "lost contact with the left pad",
             "start": {"fingers": {}, "measured": {"fingers": {}}},
             "steps": [{"index": 0, "fingers": {}, "measured": {"fingers": {}}},
                       {"index": 1, "fingers": {}, "measured": {"fingers": {}}}]}
    rows = steps.step_rows(plan, trial)
    assert [r["executed"] for r in rows] == [True, True, True] + [False] * (len(rows) - 3)
    assert [r["k"] for r in rows if r["dropped_here"]] == [2]
    assert "DROPPED at step 2" in steps.caption(rows[2], trial)
    assert "not executed" in steps.caption(rows[3], trial)


def test_bad_targets_are_one_line_exit_2_and_write_nothing(tmp_path: Path, plan):
    (tmp_path / "folder").mkdir()
    (tmp_path / "other.json").write_text(json.dumps({"schema": "vftwin-object/1"}))
    trial = tmp_path / "lonely" / "trial.json"
    trial.parent.mkdir()
    trial.write_text(json.dumps({"schema": "vftwin-trial/1"}))
    empty = tmp_path / "wrong" / "plan.json"
    empty.parent.mkdir()
    empty.write_text(json.dumps({"schema": "vftwin-plan/1", "task": "square_prism/1",
                                 "object_spec": {}, "hand_spec": {}, "start": {}, "steps": []}))
    (empty.parent / "trial.json").write_text(json.dumps({"schema": "vftwin-trial/1",
                                                         "task": "square_prism/2"}))
    good = tmp_path / "mismatch" / "plan.json"
    good.parent.mkdir()
    good.write_text(json.dumps(plan))
    (good.parent / "trial.json").write_text(json.dumps({"schema": "vftwin-trial/1",
                                                        "task": "square_prism/2"}))
    broken = tmp_path / "broken" / "plan.json"
    broken.parent.mkdir()
    broken.write_text(json.dumps(plan))
    (broken.parent / "trial.json").write_text(json.dumps({
        "schema": "vftwin-trial/1", "task": plan["task"], "n_steps": len(plan["steps"]),
        "start": {}, "steps": [{"no index": 0}]}))
    cases = {
        str(empty.parent / "trial.json"): "object_spec",
        str(good.parent / "trial.json"): "the trial ran square_prism/2",
        str(broken.parent / "trial.json"): "cannot draw this trial",
        str(tmp_path / "folder"): "summary.json",
        str(tmp_path / "other.json"): "expected a plan",
        str(trial): "--plan",
        "no_such_object": "no_such_object",
    }
    for target, words in cases.items():
        out = tmp_path / "out.html"
        r = cli("view", target, "-o", str(out))
        assert r.returncode == 2, (target, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and words in lines[0] and "internal" not in lines[0], r.stderr
        assert not out.exists()


def test_view_json_prints_one_object(tmp_path: Path):
    r = cli("view", "square_prism", "-o", str(tmp_path / "o.html"), "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["kind"] == "object" and d["size_mb"] > 1 and Path(d["output"]).is_file()


def test_campaign_overlap_plot_draws_points_below_the_threshold():
    from matplotlib.collections import PathCollection

    from vftwin.campaign import plots

    def recs(n: int, obj: str) -> list[dict]:
        return [{"status": "ok", "dropped": False, "object": obj,
                 "overlap": {"left": 0.5 + 0.01 * i, "right": 0.9}} for i in range(n)]

    fig = plots.overlap_figure(recs(2, "a") + recs(plots.POINTS_BELOW, "b"), ["a", "b"])
    ax = fig.axes[0]
    points = [c for c in ax.collections if isinstance(c, PathCollection)]
    assert len(points) == 2  # object a: one set of points per finger
    assert all(len(c.get_offsets()) == 2 for c in points)
    assert len([p for p in ax.patches if p.__class__.__name__ == "PathPatch"]) == 2  # b: boxes


def red_band(row: np.ndarray) -> bool:
    """Most of this row of pixels is the DROPPED banner's colour."""
    near = np.abs(row.astype(int) - palette.rgb(palette.DROPPED)).sum(axis=1) < 40
    return bool(near.mean() > 0.5)


def test_pictures_caption_every_frame_and_label_a_drop(tmp_path: Path):
    from PIL import Image

    from vftwin.planner.api import plan as make_plan
    from vftwin.twin import render
    from vftwin.twin.trial import run_trial

    p = make_plan(DROP_TASK, time_limit=60, model="reference")
    rec = render.Recorder(gif_path=tmp_path / "run.gif", png_path=tmp_path / "final.png",
                          goals=list(p.goals), every_s=0.5)
    res = run_trial(p, arm="floating", params=SLIPPERY, recorder=rec,
                    progress=rec.chain(None))
    assert res["dropped"]
    k = res["drop_step"] + 1
    gif = Image.open(tmp_path / "run.gif")
    cam = render.Camera()
    assert gif.size == (cam.width, cam.height + render.CAPTION_H)
    gif.seek(gif.n_frames - 1)
    last = np.asarray(gif.convert("RGB"))
    assert red_band(last[16])  # a row through the band across the top
    assert rec.step[0] == k and rec.step[1] == len(p.steps)
    png = np.asarray(Image.open(tmp_path / "final.png").convert("RGB"))
    assert red_band(png[16])
    # the caption band differs between the first frame and the last (the step changed)
    gif.seek(0)
    first = np.asarray(gif.convert("RGB"))
    h = cam.height
    assert not np.array_equal(first[h:h + 22], last[h:h + 22])


def test_demo_writes_the_view_of_its_trial(tmp_path: Path):
    """What `./dev demo` prints (the JSON form: tests/schemas/test_names.py) and writes."""
    r = cli("demo", "--task", PLAN_TASK, "--arm", "floating", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    plan = json.loads((tmp_path / "plan.json").read_text())
    steps = ", ".join(s["primitive"] for s in plan["steps"])
    assert f"plan: {len(plan['steps'])} steps ({steps})" in r.stdout
    assert f"wrote {tmp_path}/: plan.json trial.json" in r.stdout
    html = (tmp_path / "view.html").read_text()
    assert "Twin trial of " + PLAN_TASK in html and '"fig-trial"' in html
    assert (tmp_path / "execution.gif").stat().st_size > 0
    assert (tmp_path / "final.png").stat().st_size > 0


def test_plan_view_shows_each_steps_and_the_plans_predicted_success(plan):
    from vftwin.view import build, steps

    tot = plan["totals"]
    assert 0 < tot["predicted_success"] < 1  # the shipped hand has a success model
    body, _ = build.plan_section(plan, None, "fig-x")
    assert f"predicted success {100 * tot['predicted_success']:.1f} %" in body
    header, rows = steps.step_table(plan, None)
    col = header.index("predicted success")
    assert rows[0][col] == ""  # the start grasp is no step
    assert [r[col] for r in rows[1:]] == [f"{100 * s['predicted_success']:.1f} %"
                                          for s in plan["steps"]]
    row = steps.step_rows(plan, None)[1]
    assert "predicted success of this step" in steps.caption(row, None)
    bare = {**plan, "steps": [{k: v for k, v in s.items() if k != "predicted_success"}
                              for s in plan["steps"]], "totals": {"cost": tot["cost"]}}
    assert "predicted success –" in build.plan_section(bare, None, "fig-y")[0]
    assert steps.step_table(bare, None)[1][1][col] == "–"
