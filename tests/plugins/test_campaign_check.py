"""`vftwin validate` stops before any trial when a plan has a primitive without a twin
executor, naming it and its plugin (the campaign machinery with test doubles)."""

from __future__ import annotations

from typing import Any

import pytest

from tests.campaign import fakes
from vftwin.campaign import CampaignConfig, load_profile, run_campaign
from vftwin.errors import PluginError


def plan_with_unknown_primitive(payload: dict[str, Any]) -> dict[str, Any]:
    out = fakes.fake_plan(payload)
    out["steps"] = [{"index": 0, "primitive": "slide_left_up"},
                    {"index": 1, "primitive": "flip_over"}]
    out["stats"]["primitive_sources"] = {"flip_over": "vftwin-flip 0.2 (entry point flip)"}
    return out


def test_no_trial_runs_without_an_executor(tmp_path) -> None:
    out = tmp_path / "c"
    cfg = CampaignConfig(out=out, tasks=["a/1"], trials=2, workers=1,
                         noise=load_profile("default"))
    with pytest.raises(PluginError, match=r"no executor for primitive 'flip_over'.*vftwin-flip"):
        run_campaign(cfg, trial_job=fakes.fake_trial, plan_job=plan_with_unknown_primitive)
    trials = out / "trials.jsonl"
    assert not trials.exists() or trials.read_text().strip() == ""
