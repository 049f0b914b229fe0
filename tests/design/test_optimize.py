"""`vftwin design optimize` with the fake planner (tests/design/fakes.py): objectives, Pareto
front, and a study resumed after an interruption evaluates no hand twice."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vftwin.design.optimize import OptimizeConfig, parse_param, run_study
from vftwin.design.sweep import load_base
from vftwin.errors import InputError

from . import fakes
from .test_sweep import log_lines

TASKS = ["a/1", "a/2"]


def config(out: Path, **kw) -> OptimizeConfig:
    kw.setdefault("trials", 0)
    return OptimizeConfig(out=out, base=load_base("reference"), axes=["palm_width=0.5:1.5"],
                          tasks=TASKS, workers=1, **kw)


def test_study_front_and_resume_after_an_interruption(tmp_path, monkeypatch) -> None:
    """Objectives as the fake planner decides them, the Pareto front, then a trial left
    unfinished (a killed run) and --resume: no hand is evaluated twice."""
    import optuna

    log = tmp_path / "log"
    monkeypatch.setenv(fakes.LOG_ENV, str(log))
    out = tmp_path / "o"
    doc = run_study(config(out, n_trials=2, second="change"), **fakes.FAKES)
    assert len(doc["trials"]) == 2 and doc["first"] == "feasible"
    base = doc["trials"][0]  # the base hand is the first trial: on the front (change 0)
    assert base["params"] == {"palm_width": 1.0} and base["change"] == 0.0
    assert base in doc["pareto"] and base["hand"] == "palm_width-0.06"
    for t in doc["trials"]:
        res = json.loads((out / "hands" / t["hand"] / "result.json").read_text())
        palm = res["values"]["palm_width"]
        assert t["feasible"] == (2 if palm >= fakes.PALM_MIN else 0)  # the fake's rule
        assert t["change"] == pytest.approx(abs(palm / 0.06 - 1))
    # the front: no trial both plans more and changes the hand less than a front member
    for p in doc["pareto"]:
        assert not any(t["feasible"] >= p["feasible"] and t["change"] < p["change"]
                       or t["feasible"] > p["feasible"] and t["change"] <= p["change"]
                       for t in doc["trials"])
    assert (out / "pareto.png").stat().st_size > 1000
    md = (out / "pareto.md").read_text()
    assert md.startswith("# Pareto front") and "| trial | hand | palm_width |" in md
    # an interruption: a trial the killed run had started and never finished
    study = optuna.load_study(study_name="vftwin-design",
                              storage=f"sqlite:///{out.resolve() / 'study.db'}")
    study.ask({"palm_width": optuna.distributions.FloatDistribution(0.5, 1.5)})
    first = log_lines(log)
    doc = run_study(OptimizeConfig(out=out, resume=True, n_trials=4), **fakes.FAKES)
    assert len(doc["trials"]) == 4 and doc["ran_trials"] == 2 and doc["second"] == "change"
    assert doc["requeued_after_kill"] == 1
    plans = [x for x in log_lines(log) if x.startswith("plan")]
    assert len(plans) == len(set(plans))  # no (hand, task) planned twice
    assert len(plans) == len(TASKS) * len({t["hand"] for t in doc["trials"]})
    assert set(first) <= set(plans)
    with pytest.raises(InputError, match="different 'second'"):
        run_study(OptimizeConfig(out=out, resume=True, second="cost"), **fakes.FAKES)
    with pytest.raises(InputError, match="holds a study already"):
        run_study(config(out), **fakes.FAKES)


def test_bad_study_axis_is_one_line(cli, tmp_path) -> None:
    with pytest.raises(InputError, match="0 < LO < HI"):
        parse_param("palm_width=1.5:0.5", load_base("reference"))
    code, out, err = cli("design", "optimize", "--axis", "palm=0.5:1.5", "--object",
                         "square_prism", "--out", tmp_path / "o")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "valid: d_max" in err
    assert not (tmp_path / "o").exists()
    code, out, err = cli("design", "optimize", "--axis", "palm_width=0.5:1.5", "--second",
                         "beauty", "--object", "square_prism", "--out", tmp_path / "o")
    assert code == 2 and "--second must be one of change, cost" in err
