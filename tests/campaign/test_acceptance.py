"""The issue's acceptance tests, with the real planner and the real PyBullet twin."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pytest

from vftwin.campaign import load_profile, sample_params, trial_seed
from vftwin.campaign.jobs import twin_trial
from vftwin.campaign.pool import LocalPool

from .realstack import (
    SMALL_TASKS,
    cli,
    cli_popen,
    require_real_stack,
    same_outcome,
    simulate,
    stable,
    trial_lines,
)

pytestmark = pytest.mark.slow


@pytest.fixture(autouse=True)
def _real_stack() -> None:
    require_real_stack()


def wait_for_lines(out: Path, n: int, proc, timeout: float = 600) -> None:
    f = out / "trials.jsonl"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if f.is_file() and len(f.read_bytes().splitlines()) >= n:
            return
        if proc.poll() is not None:
            pytest.fail(f"campaign ended early: {proc.stderr.read()[-2000:]}")
        time.sleep(0.1)
    pytest.fail(f"no {n} trials after {timeout} s")


def test_small_nominal_campaign_end_to_end(tmp_path) -> None:
    out = tmp_path / "c"
    r = cli("validate", *SMALL_TASKS, "--trials", "2", "--noise", "nominal", "--workers", "2",
            "--out", str(out), "--json")  # fmt: skip
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)  # exactly one JSON object on stdout
    assert "validate" not in r.stderr  # no progress bar with --json
    for f in ("trials.jsonl", "campaign.json", "summary.json", "report.md", "overlap.png",
              "failure_rate.png", "failure_rate_tasks.png"):  # fmt: skip
        assert (out / f).is_file(), f
    recs = trial_lines(out)
    assert sorted((x["task"], x["trial"]) for x in recs) == [
        (t, i) for t in SMALL_TASKS for i in range(2)
    ]
    assert all(x["status"] == "ok" and x["nominal"] for x in recs), recs
    assert [o["object"] for o in summary["objects"]] == sorted(t.split("/")[0] for t in SMALL_TASKS)
    assert summary["all"]["trials"] == summary["all"]["completed"] == 4
    for row in summary["tasks"]:
        mine = [x for x in recs if x["task"] == row["task"]]
        assert row["failures"] == sum(x["dropped"] for x in mine)
        assert row["planning_time_s"] > 0 and row["execution_time_s"] > 0
        # nominal: every trial of a plan is the same trial, whatever its seed
        assert stable(mine[0])["overlap"] == stable(mine[1])["overlap"]
        assert mine[0]["dropped"] == mine[1]["dropped"]
    md = (out / "report.md").read_text()
    assert "All objects" in md and SMALL_TASKS[0] in md


def test_nominal_matches_a_plain_simulation_of_the_same_plan(tmp_path) -> None:
    """The nominal profile adds nothing: trials equal `vftwin simulate` of the same plan."""
    out = tmp_path / "c"
    r = cli("validate", *SMALL_TASKS, "--trials", "1", "--noise", "nominal", "--out", str(out),
            "--json")  # fmt: skip
    assert r.returncode == 0, r.stderr
    for rec in trial_lines(out):
        plain = simulate(out, rec["task"])
        assert rec["dropped"] == plain["dropped"], rec["task"]
        assert rec["overlap"] == plain["final"]["overlap"], rec["task"]
        assert rec["sim_time_s"] == plain["sim_time_s"], rec["task"]


def test_same_seed_same_trial() -> None:
    """One trial's seed and parameters, run in two fresh workers and once in a used one."""
    from vftwin.planner.api import plan

    p = plan(SMALL_TASKS[1], time_limit=60).to_json()  # a job payload is a document
    prof = load_profile("default")
    seed = trial_seed(0, SMALL_TASKS[1], 3)
    payload = {"plan": p, "arm": "panda", "seed": seed, "params": sample_params(prof, seed, p)}
    other = {**payload, "seed": seed + 1, "params": sample_params(prof, seed + 1, p)}
    with LocalPool(2) as pool:
        pool.submit("a", twin_trial, payload)
        pool.submit("b", twin_trial, payload)
        first = {x.job_id: x for x in (pool.wait_one(), pool.wait_one())}
        pool.submit("o", twin_trial, other)
        pool.wait_one()
        pool.submit("c", twin_trial, payload)  # a worker that ran another trial before
        first["c"] = pool.wait_one()
    vals = [first[k].value for k in "abc"]
    assert all(first[k].ok for k in "abc"), [first[k].error for k in "abc"]
    assert stable(vals[0]) == stable(vals[1]) == stable(vals[2])


def _workers_of(pid: int) -> list:
    psutil = pytest.importorskip("psutil")
    kids = psutil.Process(pid).children(recursive=True)
    return [k for k in kids if "spawn_main" in " ".join(k.cmdline())]


def test_killed_worker_is_an_error_then_resume_completes(tmp_path) -> None:
    out = tmp_path / "c"
    proc = cli_popen("validate", *SMALL_TASKS, "--trials", "3", "--workers", "2",
                     "--noise", "default", "--out", str(out))  # fmt: skip
    wait_for_lines(out, 1, proc)
    workers = _workers_of(proc.pid)
    assert workers, "no worker process found"
    workers[0].send_signal(signal.SIGKILL)
    assert proc.wait(timeout=600) == 0, proc.stderr.read()[-2000:]
    recs = trial_lines(out)
    pairs = sorted((x["task"], x["trial"]) for x in recs)
    want = [(t, i) for t in SMALL_TASKS for i in range(3)]
    assert pairs == want  # the campaign went on: every trial has one record
    errors = [x for x in recs if x["status"] == "error"]
    assert errors and all("SIGKILL" in x["error"] for x in errors)

    r = cli("validate", "--resume", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["ran_trials"] == len(errors) == s["retried_errors"]
    recs = trial_lines(out)
    assert sorted((x["task"], x["trial"]) for x in recs) == want  # no duplicate, none lost
    assert all(x["status"] == "ok" for x in recs)


def test_killed_campaign_resumes_without_duplicates_or_losses(tmp_path) -> None:
    out = tmp_path / "c"
    args = ("validate", *SMALL_TASKS, "--trials", "4", "--workers", "2", "--out", str(out))
    proc = cli_popen(*args)
    wait_for_lines(out, 2, proc)
    os.killpg(proc.pid, signal.SIGKILL)  # the campaign and its workers, mid-trial
    proc.wait()
    before = trial_lines(out, complete_only=True)
    assert 2 <= len(before) < 8
    r = cli("validate", "--resume", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    recs = trial_lines(out)
    assert sorted((x["task"], x["trial"]) for x in recs) == [
        (t, i) for t in SMALL_TASKS for i in range(4)
    ]
    assert recs[: len(before)] == before  # what was on disk is kept as it was
    assert json.loads(r.stdout)["ran_trials"] == 8 - len(before)


def test_every_catalog_task_nominal_matches_simulate(tmp_path) -> None:
    """The issue's check on every catalog task (about a minute on two cores)."""
    out = tmp_path / "c"
    r = cli("validate", "--trials", "1", "--noise", "nominal", "--out", str(out), "--json",
            timeout=5400)  # fmt: skip
    assert r.returncode == 0, r.stderr
    recs = trial_lines(out)
    summary = json.loads(r.stdout)
    assert {x["task"] for x in recs} == {
        t["task"] for t in summary["tasks"] if t["verdict"] != "no plan"
    }
    mismatches = []
    for rec in recs:
        plain = simulate(out, rec["task"])
        if not same_outcome(rec, plain):
            mismatches.append((rec["task"], rec.get("error") or rec["overlap"], plain))
    # same failure rate and overlaps as plain simulations: identical trial by trial
    assert not mismatches
