"""Campaign machinery (pool, store, resume, report) with test doubles of planner and twin.

The doubles (fakes.py) stand in for vftwin.planner.api.plan and vftwin.twin.trial.run_trial
so the machinery is tested on its own; test_acceptance.py repeats the important cases with
the real planner and twin.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.killing import kill_at_lines
from vftwin.campaign import CampaignConfig, load_profile, run_campaign
from vftwin.campaign.pool import LocalPool

from . import fakes

FAKES = {"trial_job": fakes.fake_trial, "plan_job": fakes.fake_plan}


def config(out: Path, tasks: list[str], **kw) -> CampaignConfig:
    kw.setdefault("trials", 3)
    kw.setdefault("workers", 2)
    kw.setdefault("noise", load_profile("default"))
    return CampaignConfig(out=out, tasks=tasks, **kw)


def lines(out: Path) -> list[dict]:
    return [json.loads(x) for x in (out / "trials.jsonl").read_text().splitlines()]


def test_campaign_end_to_end_with_doubles(tmp_path) -> None:
    out = tmp_path / "c"
    tasks = ["a/1", "a/2", "b/1", "b/infeasible"]
    seen = []
    s = run_campaign(config(out, tasks), on_progress=seen.append, **FAKES)
    recs = lines(out)
    assert sorted((r["task"], r["trial"]) for r in recs) == [
        (t, i) for t in tasks[:3] for i in range(3)
    ]
    assert all(r["status"] == "ok" and set(r["params"]) >= {"pad_mu_low", "grasp_offset"}
               for r in recs)  # fmt: skip
    for f in ("report.md", "summary.json", "overlap.png", "failure_rate.png", "campaign.json"):
        assert (out / f).is_file(), f
    assert len(list((out / "plans").glob("*.json"))) == 4
    assert [o["object"] for o in s["objects"]] == ["a", "b"]
    assert s["all"]["completed"] == 9
    assert s["all"]["failures"] == sum(r["dropped"] for r in recs)
    row = {r["task"]: r for r in s["tasks"]}
    assert row["b/infeasible"]["verdict"] == "no plan"
    assert row["a/1"]["plan_status"] == "solved"
    assert seen[-1].done == seen[-1].total == 9
    md = (out / "report.md").read_text()
    assert "| a |" in md and "All objects" in md and "b/infeasible" in md


def test_same_seeds_same_records_any_worker_count(tmp_path) -> None:
    a = run_campaign(config(tmp_path / "a", ["a/1", "b/1"], workers=1), **FAKES)
    b = run_campaign(config(tmp_path / "b", ["a/1", "b/1"], workers=2), **FAKES)
    key = lambda r: (r["task"], r["trial"])  # noqa: E731
    ra, rb = sorted(lines(tmp_path / "a"), key=key), sorted(lines(tmp_path / "b"), key=key)
    assert ra == rb
    assert a["tasks"] == b["tasks"]


def test_crashing_and_raising_trials_are_errors_and_the_campaign_goes_on(tmp_path) -> None:
    out = tmp_path / "c"
    s = run_campaign(config(out, ["a/1", "a/segfault", "a/raise"], trials=2), **FAKES)
    by = {}
    for r in lines(out):
        by.setdefault(r["task"], []).append(r)
    assert all(r["status"] == "ok" for r in by["a/1"]) and len(by["a/1"]) == 2
    assert all("SIGSEGV" in r["error"] for r in by["a/segfault"])
    assert all("RuntimeError: the twin refused" in r["error"] for r in by["a/raise"])
    assert s["all"]["errors"] == 4 and s["all"]["completed"] == 2
    assert "SIGSEGV" in (out / "report.md").read_text()


def test_a_hung_trial_times_out(tmp_path) -> None:
    out = tmp_path / "c"
    cfg = config(out, ["a/1", "a/hang"], trials=1, job_timeout_s=3.0)
    s = run_campaign(cfg, **FAKES)
    err = [r for r in lines(out) if r["status"] == "error"]
    assert len(err) == 1 and "timed out" in err[0]["error"]
    assert s["all"]["completed"] == 1


def test_resume_reruns_errors_only(tmp_path) -> None:
    out = tmp_path / "c"
    run_campaign(config(out, ["a/1", "a/raise"], trials=2), **FAKES)
    s = run_campaign(CampaignConfig(out=out, resume=True, workers=2), **FAKES)
    assert s["ran_trials"] == 2 and s["retried_errors"] == 2
    assert len(lines(out)) == 4
    assert len((out / "errors.jsonl").read_text().splitlines()) == 2


def test_resume_after_the_campaign_is_killed(tmp_path) -> None:
    """SIGKILL the campaign and its workers mid-run; --resume completes it exactly."""
    out = tmp_path / "c"
    tasks = ["a/1", "a/2", "b/1"]
    script = textwrap.dedent(f"""
        import sys
        sys.path[:0] = {[str(Path(__file__).parents[1]), str(Path(__file__).parents[2])]!r}
        from campaign import fakes
        from vftwin.campaign import CampaignConfig, load_profile, run_campaign
        run_campaign(CampaignConfig(out={str(out)!r}, tasks={tasks!r}, trials=4, workers=2,
                                    noise=load_profile("default")),
                     trial_job=fakes.fake_trial, plan_job=fakes.fake_plan)
    """)
    env = {**os.environ, fakes.SLOW_ENV: "0.3"}
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True)
    kill_at_lines(proc, out / "trials.jsonl", 3, "campaign")
    before = len(lines(out))
    assert 3 <= before < 12
    s = run_campaign(CampaignConfig(out=out, resume=True, workers=2), **FAKES)
    recs = lines(out)
    pairs = [(r["task"], r["trial"]) for r in recs]
    assert sorted(pairs) == [(t, i) for t in tasks for i in range(4)]  # none lost, none twice
    assert s["ran_trials"] == 12 - before and s["resumed_trials"] == before


def test_pool_replaces_a_dead_worker() -> None:
    with LocalPool(1) as pool:
        pool.submit("x", fakes.fake_trial, {"plan": {"task": "a/segfault"}, "seed": 1,
                                            "params": None})  # fmt: skip
        pool.submit("y", fakes.fake_trial, {"plan": {"task": "a/1"}, "seed": 1, "params": None})
        got = {r.job_id: r for r in (pool.wait_one(), pool.wait_one())}
    assert not got["x"].ok and "SIGSEGV" in (got["x"].error or "")
    assert got["y"].ok


@pytest.mark.parametrize("executor", ["local"])
def test_unknown_setting_combinations(tmp_path, executor: str) -> None:
    from vftwin.errors import InputError

    out = tmp_path / "c"
    run_campaign(config(out, ["a/1"], trials=1, pool=executor), **FAKES)
    with pytest.raises(InputError, match="--resume"):
        run_campaign(config(out, ["a/1"], trials=1), **FAKES)
    with pytest.raises(InputError, match="different 'tasks'"):
        run_campaign(config(out, ["a/2"], trials=1, resume=True), **FAKES)


def test_plans_are_made_once_and_can_be_reused(tmp_path) -> None:
    a = tmp_path / "a"
    run_campaign(config(a, ["a/1", "a/raise"], trials=1), **FAKES)
    plan_file = a / "plans" / "a__raise.json"
    marked = {**json.loads(plan_file.read_text()), "marker": 1}
    plan_file.write_text(json.dumps(marked))
    run_campaign(CampaignConfig(out=a, resume=True, workers=1), **FAKES)  # re-runs the error
    assert json.loads(plan_file.read_text())["marker"] == 1  # not planned again

    b = tmp_path / "b"
    cfg = config(b, ["a/1", "a/raise"], trials=1, noise=load_profile("stress"), plans_from=a)
    run_campaign(cfg, **FAKES)
    assert json.loads((b / "plans" / "a__raise.json").read_text())["marker"] == 1
