"""The campaign folder: appends, torn lines, settings on --resume."""

from __future__ import annotations

import json

import pytest

from vftwin.campaign.store import CampaignStore
from vftwin.errors import InputError

NOISE = {"schema": "vftwin-noise/1", "name": "n", "params": {}}


def rec(task: str, i: int, status: str = "ok") -> dict:
    return {"task": task, "trial": i, "status": status}


def test_append_and_read(tmp_path) -> None:
    st = CampaignStore(tmp_path)
    st.open_for_append()
    st.append(rec("a/1", 0))
    st.append(rec("a/1", 1))
    st.close()
    assert st.done() == {("a/1", 0), ("a/1", 1)}
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert all(json.loads(x)["schema"] == "vftwin-campaign-trial/1" for x in lines)


def test_torn_last_line_is_ignored_then_cut(tmp_path) -> None:
    st = CampaignStore(tmp_path)
    st.append(rec("a/1", 0))
    st.close()
    with (tmp_path / "trials.jsonl").open("ab") as fh:
        fh.write(b'{"schema": "vftwin-campaign-trial/1", "task": "a/1", "tri')
    assert st.done() == {("a/1", 0)}
    st.open_for_append()
    st.append(rec("a/1", 1))
    st.close()
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert [json.loads(x)["trial"] for x in lines] == [0, 1]


def test_errors_are_set_aside_for_a_rerun(tmp_path) -> None:
    st = CampaignStore(tmp_path)
    for r in (rec("a/1", 0), rec("a/1", 1, "error"), rec("a/1", 2)):
        st.append(r)
    st.close()
    assert st.set_aside_errors() == 1
    assert st.done() == {("a/1", 0), ("a/1", 2)}
    assert len((tmp_path / "errors.jsonl").read_text().splitlines()) == 1


def test_settings_guard_a_campaign(tmp_path) -> None:
    st = CampaignStore(tmp_path)
    s = {"tasks": ["a/1"], "trials": 2, "seed": 0, "noise": NOISE, "arm": "panda",
         "planner": {"weight": 1.0, "strategy": "astar"}}  # fmt: skip
    st.start(s, resume=False)
    st.append(rec("a/1", 0))
    st.close()
    with pytest.raises(InputError, match="--resume"):
        st.start(s, resume=False)
    with pytest.raises(InputError, match="different 'trials'"):
        st.start({**s, "trials": 3}, resume=True)
    with pytest.raises(InputError, match="different 'planner'"):
        st.start({**s, "planner": {"weight": 2.0}}, resume=True)
    asked = {k: None for k in s} | {"planner": {"weight": 1.0}}
    assert st.start(asked, resume=True)["trials"] == 2


def test_one_campaign_per_folder(tmp_path) -> None:
    st = CampaignStore(tmp_path)
    with st.locked():
        with pytest.raises(InputError, match="another"):
            with CampaignStore(tmp_path).locked():
                pass
