"""Closed loop in the twin: a disturbed start that open loop never corrects, closed loop does;
and the `vftwin next` CLI driving a whole task with states measured in the twin."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("pybullet")

# the object 5 mm off its planned place along the fingers (hand frame y) at the start grasp
DISTURBED = {"grasp_offset": [0.0, -0.005, 0.0]}


def test_disturbance_open_loop_off_target_closed_loop_recovers(plan_doc: dict[str, Any]
                                                               ) -> None:
    from vftwin.control.closed_loop import run_closed_loop_trial
    from vftwin.twin.plan_check import check_plan
    from vftwin.twin.trial import run_trial

    plan = check_plan(plan_doc)
    opened = run_trial(plan, params=DISTURBED)
    closed = run_closed_loop_trial(plan, params=DISTURBED)
    assert not opened["dropped"] and not closed["dropped"]
    assert min(opened["final"]["overlap"].values()) < 0.95  # open loop: off target
    assert min(closed["final"]["overlap"].values()) >= 0.99  # closed loop: inside the goals
    c = closed["control"]
    # the disturbed start: the plan followed on its faces (follow_plan), then re-planned
    # once spent outside the goals (the correction)
    assert c["decisions"][0]["kept_plan"].startswith("following the plan")
    assert c["replans"] >= 1 and any(d["replanned"] for d in c["decisions"])
    assert c["stop_reason"].startswith("goal reached")
    assert c["executed_steps"] == closed["executed_steps"]
    assert all({"measured", "estimate", "replanned", "plan_cost", "planning_time_s"}
               <= set(d) for d in c["decisions"])


class CliSteps:
    """A trial step source that asks `vftwin next` (in-process) for every step, through
    files, as a robot's driver would."""

    def __init__(self, cli: Any, plan_file: Path, folder: Path) -> None:
        self.cli, self.plan_file, self.folder = cli, plan_file, folder
        self.answers: list[dict[str, Any]] = []

    def next_step(self, measured: Any) -> dict[str, Any] | None:
        state = self.folder / f"state{len(self.answers)}.json"
        state.write_text(json.dumps(measured.public()))
        code, out, err = self.cli("next", "--plan", self.plan_file, "--state", state,
                                  "--memory", self.folder / "memory.json")
        assert code == 0, err
        answer = json.loads(out)  # exactly one JSON object on stdout
        self.answers.append(answer)
        return answer["step"] if answer["action"] == "step" else None


def test_cli_next_drives_a_task_end_to_end(plan_doc: dict[str, Any], tmp_path: Path,
                                           cli: Any) -> None:
    from vftwin.twin.plan_check import check_plan
    from vftwin.twin.trial import run_trial

    plan_file = tmp_path / "plan.json"
    plan_file.write_text(json.dumps(plan_doc))
    src = CliSteps(cli, plan_file, tmp_path)
    res = run_trial(check_plan(plan_doc), params=DISTURBED, steps=src)
    assert not res["dropped"]
    assert src.answers[-1]["action"] == "stop"
    assert src.answers[-1]["reason"].startswith("goal reached")
    assert min(res["final"]["overlap"].values()) >= 0.99
    assert res["executed_steps"] == len(src.answers) - 1
    # the disturbed start is followed on its faces, corrected once the plan is spent
    assert src.answers[0]["decision"]["kept_plan"].startswith("following the plan")
    assert any(a["decision"]["replanned"] for a in src.answers)
    mem = json.loads((tmp_path / "memory.json").read_text())
    assert mem["executed"] == res["executed_steps"] and len(mem["decisions"]) == len(src.answers)


def test_cli_next_bad_state_is_one_line_exit_2(plan_doc: dict[str, Any], tmp_path: Path,
                                               cli: Any) -> None:
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(json.dumps(plan_doc))
    bad = tmp_path / "state.json"
    bad.write_text(json.dumps({"fingers": {}}))
    code, out, err = cli("next", "--plan", plan_file, "--state", bad)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "measured state" in err and "fingers" in err
    code, out, err = cli("next", "--state", bad)
    assert code == 2 and "TASK or --plan" in err


def test_simulate_closed_loop_json(plan_doc: dict[str, Any], tmp_path: Path, cli: Any
                                   ) -> None:
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(json.dumps(plan_doc))
    code, out, err = cli("simulate", plan_file, "--closed-loop", "--json")
    assert code == 0, err
    res = json.loads(out)
    assert res["loop"] == "closed" and res["control"]["executed_steps"] == res["executed_steps"]
    assert len(res["control"]["decisions"]) == res["executed_steps"] + 1
    # the re-plans' search expansions, which their budget counts
    assert isinstance(res["control"]["planning_nodes"], int)
