"""`vftwin design sweep`: the real planner on one paper object (plan only), and the campaign
part with fake planner and twin (tests/design/fakes.py): outputs, resume after a kill."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.killing import kill_at_lines
from vftwin.campaign import load_profile
from vftwin.design.sweep import SweepConfig, load_base, run_sweep
from vftwin.errors import InputError

from . import fakes

ROOT = Path(__file__).resolve().parents[2]
TASKS = ["a/1", "a/2", "b/infeasible"]


def plan_file(out: Path, hand: str, task: str) -> Path:
    return out / "hands" / hand / "campaign" / "plans" / (task.replace("/", "__") + ".json")


def test_plan_only_sweep_with_the_real_planner(cli, tmp_path) -> None:
    """Two palm widths on rectangular_prism_small: each plan is made with its derived hand,
    and the 1.0x hand plans exactly as `plan` does with the reference hand."""
    from vftwin.planner.api import plan

    out = tmp_path / "s"
    code, stdout, stderr = cli("design", "sweep", "--axis", "palm_width=0.5:1:2", "--object",
                               "rectangular_prism_small", "--workers", "1", "--out", out)
    assert code == 0, stderr
    doc = json.loads((out / "sweep.json").read_text())
    assert [h["id"] for h in doc["hands"]] == ["palm_width-0.03", "palm_width-0.06"]
    for h in doc["hands"]:
        for t in h["tasks"]:
            p = json.loads(plan_file(out, h["id"], t["task"]).read_text())
            assert p["hand_spec"]["palm_width"] == h["values"]["palm_width"]
            assert (t["status"], t["cost"]) == (p["status"], p["totals"]["cost"]
                                                if p["status"] == "solved" else None)
            assert (t["reason"] is None) == (t["status"] == "solved")
    ref = doc["hands"][1]
    for t in ref["tasks"]:
        today = plan(t["task"], time_limit=120.0)
        assert t["status"] == today.status
        assert t["cost"] == (today.totals.cost if today.status == "solved" else None)
    rows = list(csv.DictReader((out / "table.csv").open()))
    assert [(r["hand"], r["feasible"]) for r in rows] == [
        (h["id"], str(h["feasible"])) for h in doc["hands"]]
    assert doc["hands"][0]["feasible"] < ref["feasible"]  # the narrow palm plans fewer
    assert (out / "plots" / "palm_width-feasible.png").stat().st_size > 1000
    assert 'href="hands/palm_width-0.03/campaign/"' in (out / "index.html").read_text()


def config(out: Path, **kw) -> SweepConfig:
    kw.setdefault("trials", 2)
    return SweepConfig(out=out, base=load_base("reference"), base_name="reference",
                       axes=["palm_width=0.5:1.5:3"], tasks=TASKS,
                       noise=load_profile("default").to_json(), workers=1, **kw)


def log_lines(path: Path) -> list[str]:
    return path.read_text().splitlines() if path.is_file() else []


def test_sweep_with_a_fake_twin(tmp_path, monkeypatch) -> None:
    log = tmp_path / "log"
    monkeypatch.setenv(fakes.LOG_ENV, str(log))
    out = tmp_path / "s"
    doc = run_sweep(config(out), **fakes.FAKES)
    narrow, ref, wide = doc["hands"]
    assert narrow["feasible"] == 0 and narrow["campaign"] is None
    assert [t["reason"] for t in narrow["tasks"]][:2] == ["palm too narrow (fake)"] * 2
    assert ref["feasible"] == wide["feasible"] == 2
    # the confirmed tasks are those the hand's own campaign trusts
    summary = json.loads((out / ref["campaign"] / "summary.json").read_text())
    trusted = {r["task"] for r in summary["tasks"] if r["verdict"] == "trust"}
    assert {t["task"] for t in ref["tasks"] if t["confirmed"]} == trusted
    assert ref["confirmed"] == len(trusted)
    assert ref["objects"]["a"] == {"tasks": 2, "feasible": 2, "confirmed": len(trusted),
                                   "mean_cost": pytest.approx(60.0)}
    trials = [x for x in log_lines(log) if x.startswith("trial")]
    assert len(trials) == 2 * 2 * 2  # two hands x two solved tasks x two trials
    assert len([x for x in log_lines(log) if x.startswith("plan")]) == 3 * 3
    html = (out / "index.html").read_text()
    assert 'href="hands/palm_width-0.06/campaign/"' in html and "confirmed" in html
    assert (out / "plots" / "palm_width-confirmed.png").is_file()
    md = (out / "summary.md").read_text().splitlines()
    assert md[2] == "| object | palm_width 0.03 | palm_width 0.06 | palm_width 0.09 |"
    assert md[4] == f"| a | 0/2 (0) | 2/2 ({len(trusted)}) | 2/2 ({wide['confirmed']}) |"
    # run again with --resume: nothing is planned or tried again
    log.unlink()
    again = run_sweep(SweepConfig(out=out, resume=True, workers=1), **fakes.FAKES)
    assert log_lines(log) == [] and again["hands"] == doc["hands"]
    with pytest.raises(InputError, match="holds a sweep already"):
        run_sweep(config(out), **fakes.FAKES)
    with pytest.raises(InputError, match="different 'trials'"):
        run_sweep(config(out, trials=3, resume=True), **fakes.FAKES)


def test_a_killed_sweep_resumes_without_repeating(tmp_path, monkeypatch) -> None:
    out, log = tmp_path / "s", tmp_path / "log"
    script = textwrap.dedent(f"""
        import sys
        sys.path[:0] = {[str(ROOT)]!r}
        from tests.design import fakes
        from tests.design.test_sweep import config
        from vftwin.design.sweep import run_sweep
        run_sweep(config(__import__("pathlib").Path({str(out)!r}), trials=4), **fakes.FAKES)
    """)
    env = {**os.environ, fakes.LOG_ENV: str(log), "VFTWIN_FAKE_TRIAL_SLEEP": "0.3"}
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True)
    trials = out / "hands" / "palm_width-0.06" / "campaign" / "trials.jsonl"
    kill_at_lines(proc, trials, 2, "the sweep")
    before = len(trials.read_bytes().splitlines())
    assert 2 <= before < 8 and not (out / "sweep.json").exists()
    plans_before = len(list(out.glob("hands/*/campaign/plans/*.json")))
    assert plans_before == 9  # every plan was made before the first trial
    log.unlink()
    monkeypatch.setenv(fakes.LOG_ENV, str(log))
    doc = run_sweep(SweepConfig(out=out, resume=True, workers=1), **fakes.FAKES)
    ran = log_lines(log)
    assert not [x for x in ran if x.startswith("plan")]  # no plan made again
    total = 2 * 2 * 4  # two feasible hands x two tasks x four trials
    assert len(ran) == total - before  # only the trials not recorded ran
    for h in doc["hands"][1:]:
        recs = [json.loads(x) for x in (out / h["campaign"] / "trials.jsonl").read_text()
                .splitlines()]
        assert sorted((r["task"], r["trial"]) for r in recs) == [
            (t, i) for t in ("a/1", "a/2") for i in range(4)]  # none lost, none twice


def test_a_refused_start_is_infeasible_and_kept(tmp_path, monkeypatch) -> None:
    log = tmp_path / "log"
    monkeypatch.setenv(fakes.LOG_ENV, str(log))
    out = tmp_path / "s"
    doc = run_sweep(SweepConfig(out=out, base=load_base("reference"), axes=["palm_width=0.07"],
                                tasks=["c/nostart"], workers=1), **fakes.FAKES)
    (t,) = doc["hands"][0]["tasks"]
    assert t["status"] == "infeasible" and t["confirmed"] is None
    assert t["reason"] == "infeasible start: c/nostart: start grasp: the fake hand cannot hold it"
    assert (out / "hands" / "palm_width-0.07" / "result.json").is_file()
    (out / "hands" / "palm_width-0.07" / "result.json").unlink()  # as if killed before the end
    log.unlink()
    again = run_sweep(SweepConfig(out=out, resume=True, workers=1), **fakes.FAKES)
    assert again["hands"][0]["tasks"] == doc["hands"][0]["tasks"] and log_lines(log) == []


def test_an_implausible_hand_is_reported_not_planned(tmp_path, monkeypatch) -> None:
    log = tmp_path / "log"
    monkeypatch.setenv(fakes.LOG_ENV, str(log))
    doc = run_sweep(SweepConfig(out=tmp_path / "s", base=load_base("reference"),
                                axes=["palm_width=0.6"], tasks=["a/1"], workers=1),
                    **fakes.FAKES)
    (h,) = doc["hands"]
    assert "palm_width" in h["problem"] and h["tasks"][0]["status"] == "invalid hand"
    assert log_lines(log) == []  # nothing planned
    assert "Implausible hands" in (tmp_path / "s" / "index.html").read_text()
