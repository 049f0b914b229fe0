"""`vftwin calibrate`: bad input is one line and exit 2 before any twin trial runs."""

from __future__ import annotations

from pathlib import Path

from tests.planner.helpers import run_cli


def test_calibrate_refuses_bad_input_in_one_line(tmp_path: Path, capsys) -> None:
    out = tmp_path / "cal"
    cases = [
        (["paper", "--params", "drop_probability"], "unknown parameter 'drop_probability'"),
        (["paper", "--params", "finger_noise", "finger_noise"], "named twice"),
        (["nothing-here", "--params", "finger_noise"], "no shipped dataset"),
        (["paper", "--params", "finger_noise", "--plans", str(tmp_path)],
         "no plan file for task"),
        (["paper", "--params", "finger_noise", "--executor", "cloud"], "--executor"),
    ]
    for args, says in cases:
        rc, _, err = run_cli(capsys, ["calibrate", *args, "--out", str(out)])
        assert rc == 2, (args, err)
        assert len(err.strip().splitlines()) == 1 and says in err, (args, err)
    assert not (out / "study.db").exists()


def test_calibrate_warns_below_four_twin_trials_a_plan(tmp_path: Path, capsys) -> None:
    # no plan files here: the run stops with exit 2 after the options are read
    args = ["calibrate", "paper", "--params", "finger_noise", "--plans", str(tmp_path),
            "--out", str(tmp_path / "cal")]
    rc, _, err = run_cli(capsys, [*args, "--trials-per-plan", "2"])
    assert rc == 2 and "warning: --trials-per-plan 2" in err and "likelihood is flat" in err
    rc, _, err = run_cli(capsys, args)  # the default: 4
    assert rc == 2 and "warning" not in err


def test_validate_checks_the_trust_threshold(tmp_path: Path, capsys) -> None:
    for bad, says in (("1.5", "must be a fraction in (0, 1]"), ("30", "did you mean 30 %")):
        rc, _, err = run_cli(capsys, ["validate", "square_prism/1", "--trust-max-failure", bad,
                                      "--out", str(tmp_path / "c")])
        assert rc == 2 and len(err.strip().splitlines()) == 1 and says in err, err
    assert not (tmp_path / "c").exists()
