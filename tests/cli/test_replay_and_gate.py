"""A campaign trial replays exactly with the command its report prints; gates exit 5.

Real planner and twin, one short task (hexagonal_prism_short/3: a short twin trial).
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest

from tests.planner.helpers import run_cli
from vftwin.campaign.gate import GATE_FAILED_EXIT, campaign_gate, trial_gate
from vftwin.campaign.pool import JobResult
from vftwin.campaign.runner import trial_record

TASK = "hexagonal_prism_short/3"
VOLATILE = ("wall_time_s",)


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from vftwin.cli.main import main

    out = tmp_path_factory.mktemp("campaign") / "c"
    rc = main(["validate", TASK, "--trials", "2", "--noise", "stress", "--workers", "1",
               "--out", str(out), "--json", "--model", "reference"])  # fmt: skip
    assert rc == 0
    return out


def test_report_prints_a_replay_command_that_reproduces_each_trial(campaign, capsys) -> None:
    records = [json.loads(x) for x in (campaign / "trials.jsonl").read_text().splitlines()]
    summary = json.loads((campaign / "summary.json").read_text())
    report = (campaign / "report.md").read_text()
    replay = summary["replay"][TASK]
    assert [t["trial"] for t in replay] == [0, 1]
    rec = next(r for r in records if r["trial"] == 1)
    cmd = next(t["command"] for t in replay if t["trial"] == 1)
    assert f"`{cmd}`" in report  # printed beside the trial
    argv = shlex.split(cmd)
    assert argv[:2] == ["vftwin", "simulate"] and "--noise" in argv  # stress: sampled params
    rc, out, err = run_cli(capsys, argv[1:] + ["--json"])
    assert rc == 0, err
    replayed = trial_record(rec["task"], rec["trial"], rec["seed"], rec["params"],
                            rec["nominal"], JobResult("x", True, json.loads(out)), rec["noise"])
    rec.pop("schema")  # the store's line header
    for k in VOLATILE:
        rec.pop(k)
        replayed.pop(k)
    assert replayed == rec  # field for field, wall time excluded
    assert replayed["twin_params"] != records[0]["twin_params"]  # the two trials differ


def test_simulate_gate_exit_status(campaign, capsys) -> None:
    plan = campaign / "plans" / (TASK.replace("/", "__") + ".json")
    rc, out, _ = run_cli(capsys, ["simulate", str(plan), "--gate", "--json"])
    res = json.loads(out)
    assert res["gate"] == trial_gate(res, 0.1)
    assert rc == (0 if res["gate"]["passed"] else GATE_FAILED_EXIT)
    # No finger can end more than 1.0 above its prediction's shortfall: --tolerance 1 passes
    # anything that kept the object; a required overlap above the prediction cannot pass.
    if not res["dropped"]:
        rc, out, _ = run_cli(capsys, ["simulate", str(plan), "--gate", "--tolerance", "1",
                                      "--json"])  # fmt: skip
        assert rc == 0 and json.loads(out)["gate"]["passed"]


def test_trial_gate_rules() -> None:
    ok = {"dropped": False, "executed_steps": 3, "n_steps": 3,
          "final": {"overlap": {"left": 0.95, "right": 0.85},
                    "predicted_overlap": {"left": 1.0, "right": 1.0}}}  # fmt: skip
    assert trial_gate(ok, 0.2)["passed"]
    failed = trial_gate(ok, 0.1)
    assert not failed["passed"] and failed["reasons"] == [
        "right overlap 0.850 is more than 0.1 below the predicted 1.000"]
    dropped = {**ok, "dropped": True, "drop_step": 1, "drop_reason": "left pad lost contact"}
    assert trial_gate(dropped, 1.0)["reasons"] == ["dropped at step 2 (left pad lost contact)"]


def test_campaign_gate_levels(campaign, capsys) -> None:
    summary = json.loads((campaign / "summary.json").read_text())
    verdict = summary["tasks"][0]["verdict"]
    for level in ("check", "avoid"):
        gate = campaign_gate(summary, level)
        fails = verdict in ("avoid", "untested", "no plan") or (level == "check"
                                                                and verdict == "check")
        assert gate["passed"] is not fails
        rc, out, _ = run_cli(capsys, ["validate", "--resume", "--out", str(campaign),
                                      "--fail-on", level, "--json"])  # fmt: skip
        assert json.loads(out)["gate"] == gate
        assert rc == (GATE_FAILED_EXIT if fails else 0)
    fake = {"tasks": [{"task": "a/1", "verdict": "trust"}, {"task": "b/1", "verdict": "check"},
                      {"task": "c/1", "verdict": "no plan"}]}  # fmt: skip
    assert [f["task"] for f in campaign_gate(fake, "check")["failing"]] == ["b/1", "c/1"]
    assert [f["task"] for f in campaign_gate(fake, "avoid")["failing"]] == ["c/1"]


def test_step_numbers_agree_between_plan_and_simulate(campaign, capsys) -> None:
    """Plan table, simulate table and the progress line all number steps 1..n (0 = grasp)."""
    plan = campaign / "plans" / (TASK.replace("/", "__") + ".json")
    n = len(json.loads(plan.read_text())["steps"])
    rc, out, err = run_cli(capsys, ["plan", TASK, "--model", "reference"])
    assert rc == 0
    lines = out.splitlines()  # the plan's table is plain text: a header, a rule, one row a step
    head = next(i for i, ln in enumerate(lines) if ln.startswith("#"))
    plan_rows = [ln.split()[0] for ln in lines[head + 2:head + 2 + n]]
    assert plan_rows == [str(i) for i in range(1, n + 1)]
    rc, out, err = run_cli(capsys, ["simulate", str(plan), "--json"])
    assert rc == 0
    ran = json.loads(out)["executed_steps"]  # fewer than n if the twin dropped the object
    assert 0 < ran <= n
    progress = [ln for ln in err.splitlines() if ln.startswith("step ")]
    assert [ln.split()[1] for ln in progress] == [f"{i}/{n}" for i in range(ran + 1)]
    assert progress[0].endswith("grasp")
    rc, out, err = run_cli(capsys, ["simulate", str(plan)])
    assert rc == 0
    progress = [ln for ln in err.splitlines() if ln.startswith("step ")]
    assert [ln.split()[1] for ln in progress] == [f"{i}/{n}" for i in range(ran + 1)]
    sim_rows = [ln.split("│")[1].strip() for ln in out.splitlines() if ln.startswith("│")]
    assert sim_rows == plan_rows[:ran]
