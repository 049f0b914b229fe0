"""The success model: data, not code (its JSON read back and checked), fitted by
scikit-learn from dataset rows, held out by seed or object, rebuilt by the tool."""

from __future__ import annotations

import json
import random

import numpy as np
import pytest

from tests.tool_loader import load_tool
from vftwin.errors import InputError
from vftwin.risk import fit
from vftwin.risk.features import FAMILIES, FEATURES
from vftwin.risk.model import DATA_DIR, load_success_model, model_from_doc

DATASET = DATA_DIR / "atlas_samples.jsonl"
CAMPAIGN = DATA_DIR / "campaign_trials.jsonl"  # fitted on
TEST = DATA_DIR / "campaign_trials_test.jsonl"  # scored on, never fitted on


def _tool():
    return load_tool("fit_success_model")


def _rows(n: int, seed: int) -> list[dict]:
    """Synthetic rows: slides fail when the contact is near the fingertip, the rest succeed
    nine times in ten."""
    rng = random.Random(seed)
    out = []
    for i in range(n):
        fam = FAMILIES[i % 4]
        f = {k: rng.uniform(0, 40) for k in FEATURES}
        ok = (f["tip_margin_mm"] > 10) if fam == "slide" else rng.random() < 0.9
        out.append(
            {
                "seed": i % 3,
                "object": f"o{i % 2}",
                "family": fam,
                "primitive": fam,
                "success": int(ok),
                "features": f,
            }
        )
    return out


def test_fit_learns_a_failure_feature_and_beats_the_base_rate_held_out():
    rows = _rows(600, 0)
    m = fit.fit(rows, "reference", "physics")
    near = {k: 20.0 for k in FEATURES} | {"tip_margin_mm": 2.0}
    far = near | {"tip_margin_mm": 35.0}
    assert m.p_success("slide", near) < 0.2 < 0.8 < m.p_success("slide", far)
    # other families: near their rate, whatever the tip margin
    assert abs(m.p_success("move", near) - 0.9) < 0.1
    ho = fit.held_out(rows, "seed", "reference", "physics")
    s = ho["scores"]
    assert s["slide"]["brier"] < 0.5 * s["slide"]["brier_base_rate"]
    assert s["all"]["brier"] < s["all"]["brier_base_rate"]
    assert len(ho["predictions"]) == len(rows)  # every row predicted once, out of its fold


def test_fit_learns_a_step_in_pad_engagement():
    """Slides that fail only below a pad engagement of 0.25 (as the campaigns' do): the
    engagement bins let the model put the risk below the threshold and none above it,
    which one slope in engagement cannot (it spreads the risk over the whole range)."""
    rng = random.Random(3)
    rows = []
    for i in range(3000):
        f = {k: 20.0 for k in FEATURES} | {"engagement": rng.uniform(0.0, 1.0)}
        ok = f["engagement"] >= 0.25 or rng.random() < 0.7
        rows.append(
            {
                "seed": i % 3,
                "object": "o",
                "family": "slide",
                "primitive": "slide",
                "success": int(ok),
                "features": f,
            }
        )
    m = fit.fit(rows, "reference", "physics")
    at = {k: 20.0 for k in FEATURES}

    def fail(e: float) -> float:
        return 1.0 - m.p_success("slide", at | {"engagement": e})

    assert 0.2 < fail(0.2) < 0.4 and 0.2 < fail(0.05) < 0.4  # about the 30 % below
    assert fail(0.3) < 0.03 and fail(0.6) < 0.01  # and next to none above


def test_model_document_round_trips_and_bad_ones_are_refused():
    m = fit.fit(_rows(200, 1), "reference", "physics")
    again = model_from_doc(json.loads(json.dumps(m.doc)), "x.json")
    f = {k: 7.0 for k in FEATURES}
    assert again.p_success("rotate", f) == m.p_success("rotate", f)
    assert again.p_success("regrasp", f) == pytest.approx(m.base_rate)  # unseen family
    for bad in (
        {**m.doc, "schema": "other"},
        {**m.doc, "coef": m.doc["coef"][:-1]},
        {**m.doc, "columns": ["x"]},
        {**m.doc, "scale": [0.0] * len(m.doc["scale"])},
        {k: v for k, v in m.doc.items() if k != "intercept"},
        [1, 2],
    ):
        with pytest.raises(InputError):
            model_from_doc(bad, "bad.json")


def test_shipped_model_is_rebuilt_by_the_tool_from_the_shipped_datasets(tmp_path, capsys):
    """The shipped model: atlas samples and campaign trials (seeds it was not scored on),
    label held; the tool rebuilds its coefficients and scores from the shipped files."""
    out, png = tmp_path / "m.json", tmp_path / "r.png"
    shipped = load_success_model("reference").doc
    assert shipped["label"] == "held"
    by = shipped["held_out"]["by"]
    args = [
        "--from-dataset",
        str(DATASET),
        "--from-dataset",
        str(CAMPAIGN),
        "--test-dataset",
        str(TEST),
        "--out",
        str(out),
        "--png",
        str(png),
        "--by",
        by,
        "--c",
        str(shipped["c_reg"]),
    ]
    assert _tool().main(args) == 0
    printed = capsys.readouterr().out
    assert f"held out by {by}" in printed and "test rows never fitted on" in printed
    new = json.loads(out.read_text())
    assert np.allclose(new["coef"], shipped["coef"], atol=1e-6)
    assert new["held_out"] == shipped["held_out"]
    assert new["tested_on"] == shipped["tested_on"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # fitted on campaign seeds it is not tested on
    fitted = set(shipped["fitted_on"]["campaign"]["seeds"])
    assert fitted and not fitted & set(shipped["tested_on"]["campaign"]["seeds"])
    # the counts are the datasets' own, never made up
    tool = _tool()
    units = fit.unit_rows(tool.read_rows(DATASET) + tool.read_rows(CAMPAIGN), "held")
    y = np.array([r["success"] for r in units])
    assert shipped["samples"] == len(units) and shipped["successes"] == int(y.sum())


def test_tool_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"family": "slide"}\n')
    out = tmp_path / "m.json"
    assert _tool().main(["--from-dataset", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("fit_success_model:") and "bad.jsonl:1" in err and "\n" not in err
    assert not out.exists()
    assert _tool().main([]) == 2  # neither atlases nor a dataset
    atlas = tmp_path / "a.json"
    atlas.write_text('{"schema": "other"}')
    assert _tool().main([str(atlas), "--out", str(out)]) == 2
    assert not out.exists()


def test_risk_campaign_tool_refuses_bad_input(capsys):
    mod = load_tool("risk_campaign")
    assert mod.main(["--sweep", "0,x"]) == 2
    assert "--sweep" in capsys.readouterr().err
    assert mod.main(["--risk", "0"]) == 2  # the risk-aware side needs lambda > 0
    assert "--risk must be > 0" in capsys.readouterr().err
    assert mod.main(["--random", "0", "--sweep", "0"]) == 2
    assert "--random N needs N >= 1" in capsys.readouterr().err


def test_risk_campaign_random_catalog_is_drawn_once_and_solved(tmp_path):
    """`--random N`: N random objects (the random atlas's generator) whose task today's
    planner solves, written once: a second call reads the same folder back."""
    from vftwin.planner.api import plan

    mod = load_tool("risk_campaign")
    folder = tmp_path / "catalog"
    tasks = mod.random_catalog(folder, 1, 32)
    assert len(tasks) == 1 and tasks[0].startswith("r0")
    files = sorted(folder.glob("*/object.json"))
    assert len(files) == 1
    doc = plan(tasks[0], catalog_dirs=[folder])
    assert doc.status == "solved" and doc.steps
    stamp = files[0].stat().st_mtime_ns
    assert mod.random_catalog(folder, 1, 32) == tasks
    assert files[0].stat().st_mtime_ns == stamp  # not drawn again
