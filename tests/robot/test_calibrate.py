"""Calibration on a fake twin: a synthetic robot with hidden parameter values is recovered
inside the reported 95 % intervals, and a study killed mid-run and resumed is the same study."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.robot import fakes
from vftwin.campaign.noise import NoiseProfile, load_profile, load_profile_file, sample_params
from vftwin.campaign.seeds import trial_seed
from vftwin.robot.calibrate import SerialPool, Setup, calibrate, history, open_study
from vftwin.robot.params import apply
from vftwin.robot.records import trial_record, write_records

ROOT = Path(__file__).resolve().parents[2]
HIDDEN = {"finger_noise": 0.012, "arm_noise": 0.001}
TASKS = {"obj_a/1": 3, "obj_a/2": 6, "obj_b/1": 10, "obj_c/1": 15, "obj_c/2": 20, "obj_b/2": 8}


def synthetic_robot(tmp: Path, n: int = 150) -> Path:
    """n trial records of the fake twin under the hidden values (seeds the study never uses)."""
    plans = tmp / "plans"
    plans.mkdir()
    base = load_profile("default")
    prof = NoiseProfile("hidden", "", apply(base.params, HIDDEN))
    recs = []
    tasks = list(TASKS)
    for i in range(n):
        task = tasks[i % len(tasks)]
        plan = fakes.fake_plan(task, TASKS[task])
        (plans / (task.replace("/", "__") + ".json")).write_text(json.dumps(plan))
        seed = trial_seed(999, task, i)
        res = fakes.fake_trial({"plan": plan, "seed": seed,
                                "params": sample_params(prof, seed, plan)})
        if res["dropped"]:
            recs.append(trial_record(task=task, trial=i, outcome="dropped"))
        else:
            ov = res["final"]["overlap"]
            recs.append(trial_record(task=task, trial=i, outcome="completed", overlap=ov))
    path = tmp / "robot.jsonl"
    write_records(path, recs)
    return path


def setup_for(records: Path, out: Path, budget: int, trials_per_plan: int = 10) -> Setup:
    return Setup(records_path=records, params=list(HIDDEN), out=out, budget=budget,
                 plans_dir=records.parent / "plans", base=load_profile("default"),
                 trials_per_plan=trials_per_plan, seed=3, trial_job=fakes.fake_trial,
                 make_pool=SerialPool)


def test_a_synthetic_robot_is_recovered_inside_the_intervals(tmp_path: Path) -> None:
    records = synthetic_robot(tmp_path)
    fit = calibrate(setup_for(records, tmp_path / "cal", budget=15))
    for p, hidden in HIDDEN.items():
        lo, hi = fit["params"][p]["ci95"]
        assert lo <= hidden <= hi, (p, hidden, fit["params"][p])
        assert hi - lo < 0.5 * (fit["params"][p]["range"][1] - fit["params"][p]["range"][0])
    assert set(fit["loo"]) == {"obj_a", "obj_b", "obj_c"}
    prof = load_profile_file(fit["files"]["profile"])  # what --noise FILE reads
    assert prof.params["finger_noise"]["value"] == pytest.approx(
        fit["params"]["finger_noise"]["value"])
    report = Path(fit["files"]["report"]).read_text()
    assert "Leave one object out" in report and "(base)" in report


RUN = """
import sys
from pathlib import Path
from tests.robot.test_calibrate import setup_for
from vftwin.robot.calibrate import calibrate
calibrate(setup_for(Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]), 3))
"""


def _count(db: Path, state: str = "COMPLETE") -> int:
    if not db.is_file():
        return 0
    try:
        with sqlite3.connect(db, timeout=5) as c:
            return c.execute("SELECT COUNT(*) FROM trials WHERE state = ?", (state,)).fetchone()[0]
    except sqlite3.OperationalError:  # tables not made yet
        return 0


def _study(out: Path) -> list[tuple]:
    s = setup_for(out.parent / "robot.jsonl", out, 1, 3)
    from vftwin.robot.calibrate import load

    return [(h["values"], h["loglik"], h["base"]) for h in history(open_study(load(s)))]


def test_a_killed_and_resumed_study_is_the_same_study(tmp_path: Path) -> None:
    records = synthetic_robot(tmp_path, n=30)
    budget = 5
    calibrate(setup_for(records, tmp_path / "whole", budget, 3))
    env = {**os.environ, "PYTHONPATH": str(ROOT), fakes.SLEEP_ENV: "0.02"}
    proc = subprocess.Popen([sys.executable, "-c", RUN, str(records), str(tmp_path / "cut"),
                             str(budget)], cwd=ROOT, env=env)
    db = tmp_path / "cut" / "study.db"
    deadline = time.monotonic() + 60
    # kill it inside a twin campaign: 2 trials finished, the third running
    while not (_count(db) >= 2 and _count(db, "RUNNING") == 1) and \
            time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    cut = _count(db)
    assert 2 <= cut < budget, cut
    assert _count(db, "RUNNING") <= 1  # the kill (almost always) left a trial half done
    calibrate(setup_for(records, tmp_path / "cut", budget, 3))  # the same command resumes
    whole, resumed = _study(tmp_path / "whole"), _study(tmp_path / "cut")
    assert len(whole) == len(resumed) == budget
    assert whole == resumed
    assert whole[0][2] and not any(b for _, _, b in whole[1:])  # the base profile first


def test_leave_one_out_refits_without_the_held_out_objects_records(tmp_path: Path,
                                                                  monkeypatch) -> None:
    """Each held-out object gets a study of its own: none of its twin trials, none of its
    likelihood terms; then only its plans run, under that study's best values."""
    from vftwin.robot import calibrate as cal

    records = synthetic_robot(tmp_path, n=60)
    ran: list[tuple[str, str]] = []  # (phase, task)
    phase = {"now": "main"}
    run_study = cal.run_study

    def study(s: Setup):
        phase["now"] = f"refit without {s.exclude[0]}" if s.exclude else "main"
        try:
            return run_study(s)
        finally:
            phase["now"] = f"predict {s.exclude[0]}" if s.exclude else "main"

    monkeypatch.setattr(cal, "run_study", study)

    def job(payload: dict) -> dict:
        ran.append((phase["now"], payload["plan"]["task"]))
        return fakes.fake_trial(payload)

    setup = setup_for(records, tmp_path / "cal", budget=3, trials_per_plan=2)
    setup.trial_job, setup.loo_budget, setup.loo_trials_per_plan = job, 5, 4
    fit = calibrate(setup)
    objs = ["obj_a", "obj_b", "obj_c"]
    assert fit["loo_refit"] and set(fit["loo"]) == set(objs)
    assert len([t for p, t in ran if p == "main"]) == 3 * 2 * len(TASKS)
    main_values = [h["values"] for h in history(open_study(load_setup(records, tmp_path)))]
    for obj in objs:
        own = sorted(t for t in TASKS if t.startswith(obj))
        refit = {t for p, t in ran if p == f"refit without {obj}"}
        assert not refit & set(own), obj  # the refit never ran the held-out object
        pred = [t for p, t in ran if p == f"predict {obj}"]
        assert sorted(set(pred)) == own and len(pred) == 4 * len(own)
        sub = setup_for(records, tmp_path / "cal" / "loo" / obj, 1, 2)
        sub.exclude = [obj]
        hist = history(open_study(cal.load(sub)))
        assert len(hist) == 5
        assert [h["values"] for h in hist[:3]] == main_values  # the shared seeded start
        for h in hist:
            assert obj not in h["twin"] and obj not in h["terms"]["drops"]
        best = max(hist, key=lambda h: h["loglik"])
        assert fit["loo"][obj]["values"] == best["values"]
        assert fit["loo"][obj]["fitted_on"] == [o for o in objs if o != obj]
        assert fit["loo"][obj]["twin_trials"] == 4 * len(own)
    # trials 3-4 of the first refit were new: it ran them (on the other objects' plans)
    assert {t for p, t in ran if p == "refit without obj_a"}
    report = Path(fit["files"]["report"]).read_text()
    assert "refitted" in report and "Refits without each object" in report
    from vftwin.view.calibration import write_html

    page = write_html(tmp_path / "report.html", fit, fit["meta"]).read_text()
    assert "Study history" in page and "refitted, a study per object without it" in page
    for obj in objs:
        assert f"<td>{obj}</td>" in page


def test_a_prediction_at_values_already_run_reuses_those_twin_trials(tmp_path: Path,
                                                                     monkeypatch) -> None:
    """At the study's trials per plan, a held-out object's prediction under values the main
    study ran is that study's campaign of the object (same seeds, same twin trials): not run
    again, and the same counts as a prediction that runs it."""
    from vftwin.robot import calibrate as cal

    records = synthetic_robot(tmp_path, n=60)
    predicting = {"now": False}
    run_study = cal.run_study

    def study(s: Setup):
        predicting["now"] = False
        try:
            return run_study(s)
        finally:
            predicting["now"] = bool(s.exclude)

    monkeypatch.setattr(cal, "run_study", study)
    ran: list[str] = []

    def job(payload: dict) -> dict:
        if predicting["now"]:
            ran.append(payload["plan"]["task"])
        return fakes.fake_trial(payload)

    setup = setup_for(records, tmp_path / "cal", budget=3, trials_per_plan=2)
    setup.trial_job, setup.loo_budget = job, 3  # the refits: the main study's first 3 trials
    fit = calibrate(setup)
    assert ran == []  # every best value was one the main study ran
    main = {json.dumps(h["values"], sort_keys=True): h["twin"]
            for h in history(open_study(load_setup(records, tmp_path)))}
    for obj, v in fit["loo"].items():
        twin = main[json.dumps(v["values"], sort_keys=True)][obj]
        assert v["twin_dropped"] == sum(p["dropped"] for p in twin["plans"].values())
        assert v["twin_trials"] == sum(p["trials"] for p in twin["plans"].values())
    # at other trials per plan than the study's there is nothing to reuse: every held-out
    # plan runs
    again = setup_for(records, tmp_path / "cal2", budget=3, trials_per_plan=2)
    again.trial_job, again.loo_budget, again.loo_trials_per_plan = job, 3, 1
    calibrate(again)
    assert sorted(set(ran)) == sorted(TASKS)


def load_setup(records: Path, tmp: Path) -> Setup:
    from vftwin.robot.calibrate import load

    return load(setup_for(records, tmp / "cal", 1, 2))


def test_the_html_report_escapes_what_the_records_hold(tmp_path: Path) -> None:
    from vftwin.view.calibration import write_html

    p = {"twin_dropped": 1, "twin_trials": 4, "pi95": [0, 3], "inside": True, "overlap": 0.8}
    fit = {"robot": {"<b>x</b>": {"trials": 5, "dropped": 1}}, "fitted": {"<b>x</b>": p},
           "default": {"<b>x</b>": p}, "loo": {"<b>x</b>": p}, "loo_inside": 1, "trials": 1,
           "params": {"grip_droop": {"value": 0.1, "unit": "1/s", "ci95": [0, 0.2],
                                     "at_bound": True, "range": [0, 0.25], "meaning": "m"}}}
    meta = {"records": "<script>alert(1)</script>", "base": "default", "trials_per_plan": 1,
            "arm": "panda", "seed": 0, "history": [
                {"number": 0, "base": True, "values": {"grip_droop": 0.1}, "loglik": -3.0}]}
    text = write_html(tmp_path / "r.html", fit, meta).read_text()
    assert "<script>alert(1)" not in text and "&lt;script&gt;alert(1)" in text
    assert "<b>x</b>" not in text and "1/5 = 20 % (95 % 4–62 %)" in text
