"""The example third-party primitive (plugins/vftwin-regrasp) changes what can be planned, and
the twin executes it: `rectangular_prism_large/2` is infeasible with the nine built-in
primitives and solved with a regrasp, planned and simulated through the CLI."""

from __future__ import annotations

import json

from tests.plugins.conftest import twin_probe, vftwin

TASK = "rectangular_prism_large/2"


def test_regrasp_makes_a_paper_task_solvable_and_the_twin_executes_it(regrasp_site, tmp_path):
    r = vftwin(["plan", TASK, "--json"], regrasp_site, plugins="none")
    assert r.returncode == 3 and json.loads(r.stdout)["status"] == "infeasible"

    plan = tmp_path / "plan.json"
    r = vftwin(["plan", TASK, "--heuristic", "unfold-regrasp", "-o", str(plan), "--json"],
               regrasp_site, plugins="regrasp")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["status"] == "solved" and out["cost"] == 30.0
    assert out["actions"] == ["regrasp_ccw"]
    assert out["stats"]["heuristic_admissible"] is True
    doc = json.loads(plan.read_text())
    step = doc["steps"][0]
    assert step["family"] == "regrasp" and step["params"]["turn_angle_deg"] == 90.0
    assert doc["stats"]["primitive_sources"]["regrasp_ccw"].startswith("vftwin-regrasp 0.1.0")

    r = vftwin(["simulate", str(plan), "--json"], regrasp_site, plugins="regrasp")
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert not res["dropped"] and res["executed_steps"] == 1
    assert res["steps"][0]["face_match"]
    pred, meas = res["final"]["predicted_overlap"], res["final"]["overlap"]
    assert all(abs(meas[s] - pred[s]) <= 0.10 for s in ("left", "right")), (meas, pred)

    # without the plugin the twin refuses the plan before PyBullet starts, naming the plugin
    r = vftwin(["simulate", str(plan)], regrasp_site, plugins="none")
    assert r.returncode == 4
    assert "no executor for primitive 'regrasp_ccw'" in r.stderr
    assert "vftwin-regrasp 0.1.0" in r.stderr and "pybullet" not in r.stderr.lower()
    assert r.stderr.strip().count("\n") == 0


def test_unfold_says_it_is_not_admissible_with_a_regrasp(regrasp_site):
    r = vftwin(["plugins", "list", "--json"], regrasp_site, plugins="regrasp")
    assert r.returncode == 0, r.stderr
    rows = {(p["kind"], p["name"]): p for p in json.loads(r.stdout)["plugins"]}
    unfold = rows[("heuristic", "unfold")]
    assert unfold["claims_admissible"] and not unfold["admissible"]
    assert any("regrasp" in why for why in unfold["assumptions_unmet"])
    assert rows[("heuristic", "unfold-regrasp")]["admissible"] is True
    for name in ("regrasp_ccw", "regrasp_cw"):
        assert rows[("primitive", name)]["executor"] is True
        assert rows[("primitive", name)]["executor_source"].startswith("vftwin-regrasp")
    r = vftwin(["plan", TASK, "--json"], regrasp_site, plugins="regrasp")
    doc = json.loads(r.stdout)
    assert doc["stats"]["heuristic_admissible"] is False
    assert doc["stats"]["heuristic_assumptions_unmet"]


def test_the_twin_loads_only_the_regrasp_twin_half(regrasp_site):
    """Two entry points: the twin registry imports `vftwin_regrasp.executors` (group
    `vftwin.twin`), never the planner half (`vftwin_regrasp.planner`, the model) nor the
    planner; both halves name the same primitives (`plugins list` above)."""
    got = twin_probe(regrasp_site, plugins="regrasp")
    assert set(got["executors"]) == {"regrasp_ccw", "regrasp_cw"}
    assert all(s.startswith("vftwin-regrasp 0.1.0") for s in got["executors"].values())
    assert got["modules"] == ["vftwin_regrasp", "vftwin_regrasp.executors"]
    assert twin_probe(regrasp_site, plugins="none")["executors"] == {}
