"""Success-model rows from campaign trials (vftwin/risk/trials.py): a trial's steps up to
its drop, held or dropped there, summed per seed, task and step; the "held" label of atlas
and campaign rows; a fixed test set scored, never fitted on."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from tests.tool_loader import load_tool
from vftwin.errors import InputError
from vftwin.risk import fit
from vftwin.risk.features import FEATURES
from vftwin.risk.trials import aggregate, campaign_rows, plan_step_features

TASK = "square_prism/2"


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A one-task open-loop campaign of two real trials (nominal noise), the second's record
    then made to drop at step 3."""
    from vftwin.campaign import CampaignConfig, load_profile, run_campaign

    out = tmp_path_factory.mktemp("camp") / "c"
    run_campaign(
        CampaignConfig(
            out=out, tasks=[TASK], trials=2, noise=load_profile("nominal"), seed=7, workers=1
        )
    )
    lines = (out / "trials.jsonl").read_text().splitlines()
    recs = [json.loads(x) for x in lines]
    drop = copy.deepcopy(recs[1])
    drop.update(
        {
            "dropped": True,
            "drop_step": 3,
            "executed_steps": 4,
            "drop_reason": "lost contact with the left pad",
            "steps": drop["steps"][:4],
        }
    )
    (out / "trials.jsonl").write_text(json.dumps(recs[0]) + "\n" + json.dumps(drop) + "\n")
    return out


def test_rows_are_the_steps_each_trial_reached_and_the_drop_is_its_last(campaign: Path):
    rows = campaign_rows(campaign)
    plan = json.loads((campaign / "plans" / "square_prism__2.json").read_text())
    n = len(plan["steps"])
    by_trial: dict[int, list[dict[str, Any]]] = {}
    for r in rows:
        by_trial.setdefault(r["trial"], []).append(r)
    assert [len(by_trial[t]) for t in (0, 1)] == [n, 4]
    assert all(r["held"] == 1 for r in by_trial[0])
    assert [r["held"] for r in by_trial[1]] == [1, 1, 1, 0]
    assert {r["seed"] for r in rows} == {7}
    feats = plan_step_features(TASK, plan)
    for r in by_trial[0]:
        fam, prim, f = feats[r["step"]]
        assert (r["family"], r["primitive"], r["features"]) == (fam, prim, f)
        assert set(f) == set(FEATURES)
    agg = aggregate(rows)
    assert len(agg) == n and sum(a["n"] for a in agg) == len(rows)
    assert [(a["step"], a["n"], a["drops"]) for a in agg if a["drops"]] == [(3, 2, 1)]


def test_closed_loop_and_non_campaign_folders_are_refused(campaign: Path, tmp_path: Path):
    with pytest.raises(InputError, match="not a campaign folder"):
        campaign_rows(tmp_path)
    closed = tmp_path / "closed"
    closed.mkdir()
    doc = json.loads((campaign / "campaign.json").read_text())
    (closed / "campaign.json").write_text(json.dumps({**doc, "loop": "closed"}))
    with pytest.raises(InputError, match="closed-loop"):
        campaign_rows(closed)


def test_labels_held_and_landed():
    f = {k: 1.0 for k in FEATURES}
    atlas = [
        {"family": "slide", "features": f, "seed": 0, "object": "o", "success": 0, "kind": k}
        for k in ("off_target", "drop")
    ]
    camp = [
        {
            "source": "campaign",
            "family": "pivot",
            "features": f,
            "seed": 4,
            "object": "o",
            "task": "o/1",
            "step": 0,
            "n": 5,
            "drops": 2,
        }
    ]
    held = fit.unit_rows(atlas + camp, "held")
    assert [r["success"] for r in held[:2]] == [1, 0]  # stopped short: held; a drop: not
    assert sorted(r["success"] for r in held[2:]) == [0, 0, 1, 1, 1]
    assert [r["success"] for r in fit.unit_rows(atlas, "landed")] == [0, 0]
    with pytest.raises(InputError, match="label held"):
        fit.unit_rows(camp, "landed")
    with pytest.raises(InputError):
        fit.unit_rows(atlas, "other")


def test_tool_fits_on_campaign_rows_and_scores_a_test_set_it_did_not_fit(
    campaign: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    tool = load_tool("fit_success_model")
    data, out = tmp_path / "c.jsonl", tmp_path / "m.json"
    atlas = Path(fit.__file__).resolve().parents[1] / "data" / "success" / "atlas_samples.jsonl"
    assert (
        tool.main(
            [
                "--from-dataset",
                str(atlas),
                "--campaign",
                str(campaign),
                "--campaign-dataset",
                str(data),
                "--test-campaign",
                str(campaign),
                "--out",
                str(out),
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "test rows never fitted on" in printed
    doc = json.loads(out.read_text())
    assert doc["label"] == "held"
    assert doc["fitted_on"]["campaign"]["seeds"] == [7]
    assert doc["tested_on"]["campaign"] == {"seeds": [7]}
    assert doc["tested_on"]["all"]["failures"] == 1
    rows = tool.read_rows(data)
    assert sum(r["drops"] for r in rows) == 1 and all(r["source"] == "campaign" for r in rows)
    # the rows written are the rows read back: the same model from the dataset
    again = tmp_path / "m2.json"
    assert (
        tool.main(["--from-dataset", str(atlas), "--from-dataset", str(data), "--out", str(again)])
        == 0
    )
    assert json.loads(again.read_text())["coef"] == doc["coef"]


def test_first_failure_is_a_drop_or_a_step_off_the_planned_faces():
    from vftwin.risk.trials import first_failure

    ok = [{"index": i, "face_match": True} for i in range(5)]
    assert first_failure({"dropped": False, "steps": ok}, 5) is None
    turned = [*ok[:2], {"index": 2, "face_match": False}, *ok[3:]]
    assert first_failure({"dropped": False, "steps": turned}, 5) == (2, "faces")
    assert first_failure({"dropped": True, "drop_step": 3, "steps": ok[:4]}, 5) == (3, "drop")
    assert first_failure({"dropped": True, "drop_step": 3, "steps": turned[:4]}, 5) == (
        2,
        "faces",
    )
    assert first_failure({"dropped": True, "drop_step": -1, "steps": []}, 5) == -1
