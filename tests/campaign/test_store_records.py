"""Lines of trials.jsonl checked on reading and set aside on --resume (not counted, no
traceback), and a full disk during `vftwin validate` as one line and exit 1. Planner and twin
are the test doubles of fakes.py."""

from __future__ import annotations

import errno
import json
import os
from pathlib import Path
from typing import Any

import pytest

from vftwin.campaign import CampaignConfig, load_profile, run_campaign
from vftwin.campaign.runner import Campaign
from vftwin.campaign.store import REJECTED_FILE, CampaignStore
from vftwin.errors import InputError

from . import fakes

FAKES = {"trial_job": fakes.fake_trial, "plan_job": fakes.fake_plan}
TASK = "square_prism/1"  # a real task id (the CLI resolves it); the doubles plan and run it
TRIAL = "vftwin-campaign-trial/1"


def campaign(out: Path, trials: int = 4) -> None:
    run_campaign(CampaignConfig(out=out, tasks=[TASK], trials=trials, workers=1,
                                noise=load_profile("default")), **FAKES)


def lines(out: Path) -> list[bytes]:
    return (out / "trials.jsonl").read_bytes().splitlines(keepends=True)


def invalid_lines(out: Path) -> list[bytes]:
    """Lines that are no valid record of the 4-trial campaign of TASK in `out`."""
    good = json.loads(lines(out)[0])
    return [
        b"[1,2]\n",
        (json.dumps({**good, "trial": 99}) + "\n").encode(),  # past the 4 trials
        (json.dumps({**good, "trial": "3"}) + "\n").encode(),  # wrong type
        (json.dumps({**good, "trial": 2, "status": 5}) + "\n").encode(),
        (json.dumps({**good, "task": "square_prism/2"}) + "\n").encode(),  # not its task
        (json.dumps({"task": TASK, "trial": 1, "status": "ok"}) + "\n").encode(),  # no schema
        b"{not json\n",
        b"\n",
    ]


def damage(out: Path, keep: int = 2, torn: bool = True) -> list[bytes]:
    """Keep the first `keep` trial lines, add every invalid one (and a torn last line)."""
    bad = invalid_lines(out)
    data = b"".join(lines(out)[:keep] + bad)
    if torn:
        data += b'{"schema": "vftwin-campaign-trial/1", "task": "squ'
    (out / "trials.jsonl").write_bytes(data)
    return bad


def test_reading_an_invalid_line_is_one_clear_error(tmp_path: Path) -> None:
    out = tmp_path / "c"
    campaign(out)
    damage(out)
    st = CampaignStore(out)
    with pytest.raises(InputError) as e:
        st.records()
    msg = str(e.value)
    assert msg.startswith(f"{out / 'trials.jsonl'}: line 3: ") and "a list" in msg, msg
    assert "--resume" in msg and "\n" not in msg


@pytest.mark.parametrize("n, words", [
    (0, "expected a trial record"), (1, "trial: 99 is past the campaign's 4 trials"),
    (2, "trial: expected an integer"), (3, "status"), (4, "not one of the campaign's"),
    (5, "schema"), (6, "not a JSON line"), (7, "an empty line")])
def test_each_kind_of_invalid_line_says_why(tmp_path: Path, n: int, words: str) -> None:
    out = tmp_path / "c"
    campaign(out)
    bad = invalid_lines(out)[n]
    (out / "trials.jsonl").write_bytes(b"".join(lines(out)[:1]) + bad)
    good, rejected = CampaignStore(out).scan()
    assert [g[0] for g in good] == [1]
    assert len(rejected) == 1 and rejected[0][0] == 2 and words in rejected[0][2], rejected


def test_set_aside_moves_invalid_lines_out_and_keeps_the_valid_ones(tmp_path: Path) -> None:
    out = tmp_path / "c"
    campaign(out)
    before = lines(out)
    bad = damage(out)
    st = CampaignStore(out)
    notes = st.set_aside_invalid()
    assert len(notes) == 6 and "3 more invalid lines" in notes[-1], notes
    assert all("trials.jsonl: line" in n for n in notes[:5])
    assert lines(out) == before[:2]  # the valid lines, whole, in order; the torn line gone
    assert (out / REJECTED_FILE).read_bytes() == b"".join(bad)
    assert st.done() == {(TASK, 0), (TASK, 1)}
    assert st.set_aside_invalid() == []  # nothing left to set aside


def test_resume_sets_invalid_lines_aside_and_completes_exactly(tmp_path: Path) -> None:
    out = tmp_path / "c"
    campaign(out)
    complete = sorted(json.loads(x)["trial"] for x in lines(out))
    damage(out, keep=2)
    s = run_campaign(CampaignConfig(out=out, resume=True, workers=1), **FAKES)
    recs = [json.loads(x) for x in lines(out)]
    assert sorted(r["trial"] for r in recs) == complete == [0, 1, 2, 3]  # 0 lost, 0 duplicated
    assert all(r["task"] == TASK for r in recs)
    assert s["ran_trials"] == 2 and s["resumed_trials"] == 2
    assert s["tasks"][0]["completed"] == 4  # trial 99 and the rest are not counted


def validate_in_process(monkeypatch: pytest.MonkeyPatch, *args: str) -> int:
    """`vftwin validate ARGS` in this process, with the doubles for planner and twin."""
    import vftwin.campaign as campaign_pkg
    from vftwin.cli.main import main

    def doubles(cfg: CampaignConfig, **kw: Any) -> dict[str, Any]:
        return Campaign(cfg, **FAKES, **kw).run()

    monkeypatch.setattr(campaign_pkg, "run_campaign", doubles)
    return main(["validate", *args, "--workers", "1", "--json"])


def test_validate_resume_warns_about_each_line_set_aside(tmp_path: Path, capsys,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "c"
    assert validate_in_process(monkeypatch, TASK, "--trials", "4", "--out", str(out)) == 0
    damage(out, keep=3, torn=False)
    capsys.readouterr()
    assert validate_in_process(monkeypatch, "--resume", "--out", str(out)) == 0
    cap = capsys.readouterr()
    warnings = [x for x in cap.err.splitlines() if x.startswith("warning: ")]
    assert len(warnings) == 6 and "Traceback" not in cap.err, cap.err
    assert "line 5: trial: 99 is past the campaign's 4 trials" in cap.err
    summary = json.loads(cap.out)
    assert summary["tasks"][0]["completed"] == 4 and summary["ran_trials"] == 1


def _trials_fd(fd: int) -> bool:
    try:
        return os.readlink(f"/proc/self/fd/{fd}").endswith("trials.jsonl")
    except OSError:
        return False


def test_disk_full_writing_a_trial_is_one_line_and_exit_1(tmp_path: Path, capsys,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "c"
    assert validate_in_process(monkeypatch, TASK, "--trials", "4", "--out", str(out)) == 0
    damage(out, keep=1, torn=False)
    real_write = os.write
    calls = {"n": 0}

    def full(fd: int, data: bytes) -> int:
        if _trials_fd(fd):
            calls["n"] += 1
            if calls["n"] == 2:  # the second record: half of it, then the disk is full
                return real_write(fd, data[: len(data) // 2])
            if calls["n"] >= 3:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_write(fd, data)

    monkeypatch.setattr(os, "write", full)
    capsys.readouterr()
    code = validate_in_process(monkeypatch, "--resume", "--out", str(out))
    err = capsys.readouterr().err
    errors = [x for x in err.splitlines() if x.startswith("error: ")]
    assert code == 1, err
    assert errors == [f"error: disk full writing {out / 'trials.jsonl'}; free space and rerun "
                      "with --resume"], err
    assert "Traceback" not in err and "internal" not in err
    assert all(x.endswith(b"\n") for x in lines(out))  # no half line left behind
    monkeypatch.setattr(os, "write", real_write)
    assert validate_in_process(monkeypatch, "--resume", "--out", str(out)) == 0
    assert sorted(json.loads(x)["trial"] for x in lines(out)) == [0, 1, 2, 3]


def test_disk_full_writing_the_summary_is_one_line_and_exit_1(tmp_path: Path, capsys,
                                                              monkeypatch: pytest.MonkeyPatch
                                                              ) -> None:
    import vftwin.storage as storage

    out = tmp_path / "c"
    real = storage.atomic_write_bytes

    def full(path: Path | str, data: bytes) -> None:
        if Path(path).name == "summary.json":
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # as fh.write raises it
        real(path, data)

    monkeypatch.setattr(storage, "atomic_write_bytes", full)
    code = validate_in_process(monkeypatch, TASK, "--trials", "2", "--out", str(out))
    err = capsys.readouterr().err
    assert code == 1, err
    assert err.strip().splitlines()[-1] == (f"error: disk full writing in {out}; free space "
                                            "and rerun with --resume"), err
    assert "Traceback" not in err
    assert len(lines(out)) == 2  # the trials are recorded: --resume only writes the report
