"""Start grasps checked like every other state (issue 28): a start with the pads in the table,
past the object's top or off the face, a distal along the face normal, a right face not
opposite the left one, a negative d or a zero distal is refused with its reason wherever a
start is read: an object.json's tasks, `plan`, `tasks add` and a plan file for `simulate`."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from tests.planner.helpers import run_cli
from vftwin.errors import InfeasibleError
from vftwin.model.catalog import Catalog
from vftwin.model.objects import StartGrasp
from vftwin.planner.api import check_start, make_problem, plan
from vftwin.twin.plan_check import check_plan

ROOT = Path(__file__).resolve().parents[2]
GOOD = {"left_face": "4", "right_face": "2", "distal": [0.0, 1.0, 0.0], "d_left": 0.1,
        "d_right": 0.1, "z": 0.0}  # square_prism/1: 25 x 25 x 80 mm, the hand normal +z
# start changes that `plan` refuses (exit 3) and a word of the reason; the pad is 30 mm tall
INFEASIBLE = {
    "table": ({"z": -0.0276}, "reach into the table"),  # the pad centre 12.4 mm up
    "top": ({"z": 0.045}, "past the object's top"),  # the pad centre 85 mm up, the top 80
    "offface": ({"z": 0.06}, "does not touch face"),  # the pad's lower edge above the top
}
# changes that make the object.json itself invalid (exit 2), and the field named
INVALID = {
    "normal": ({"distal": [-1.0, 0.0, 0.0]}, "tasks.1.start.distal", "along the face's normal"),
    "notopp": ({"right_face": "1"}, "tasks.1.start.right_face", "not the face opposite"),
    "zerodistal": ({"distal": [0.0, 0.0, 0.0]}, "tasks.1.start.distal", "non-zero direction"),
    "negd": ({"d_left": -1.0}, "tasks.1.start.d_left", ""),
}


def _object(catalog: Path, name: str, start: dict[str, Any]) -> None:
    spec = json.loads((ROOT / "objects" / "square_prism" / "object.json").read_text())
    spec["name"] = name
    for k in ("mesh", "preview"):
        spec.pop(k, None)
    spec["tasks"] = {"1": {"start": start, "goals": ["goal1_f1", "goal1_f3"]}}
    (catalog / name).mkdir(parents=True)
    (catalog / name / "object.json").write_text(json.dumps(spec, indent=1) + "\n")


@pytest.fixture
def catalog(tmp_path: Path) -> Path:
    cat = tmp_path / "catalog"
    _object(cat, "sq_good", GOOD)
    for name, (change, *_rest) in {**INFEASIBLE, **INVALID}.items():
        _object(cat, f"sq_{name}", {**GOOD, **change})
    return cat


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]


@pytest.mark.parametrize("name", sorted(INFEASIBLE))
def test_plan_refuses_a_start_the_hand_cannot_hold(capsys, catalog: Path, name: str) -> None:
    rc, _, err = run_cli(capsys, ["plan", f"sq_{name}/1", "--catalog", str(catalog),
                                  "--no-cache"])
    assert rc == 3 and INFEASIBLE[name][1] in _one_line(err), err


@pytest.mark.parametrize("name", sorted(INVALID))
def test_an_object_file_with_an_impossible_start_is_refused(capsys, catalog: Path,
                                                           name: str) -> None:
    _, field, why = INVALID[name]
    for args in (["plan", f"sq_{name}/1", "--no-cache"], ["objects", "show", f"sq_{name}"]):
        rc, _, err = run_cli(capsys, [*args, "--catalog", str(catalog)])
        line = _one_line(err)
        assert rc == 2 and field in line and why in line, err


def test_the_good_start_plans(capsys, catalog: Path) -> None:
    rc, _, err = run_cli(capsys, ["plan", "sq_good/1", "--catalog", str(catalog), "--no-cache"])
    assert rc == 0, err


ADD = ["tasks", "add", "sq_good", "t2", "--left-face", "4", "--distal", "0,1,0",
       "--d-right", "0.1", "--goal", "goal1_f1"]


@pytest.mark.parametrize(("extra", "code", "why"), [
    (["--d-left", "0.1", "--z", "-0.0276"], 3, "reach into the table"),
    (["--d-left", "0.1", "--z", "0.045"], 3, "past the object's top"),
    (["--d-left", "0.1", "--z", "0.06"], 2, "does not touch its face"),
    (["--d-left", "-1"], 2, "outside the hand's range"),
    (["--d-left", "0.1", "--distal", "-1,0,0"], 2, "not perpendicular"),
    (["--d-left", "0.1", "--distal", "0,0,0"], 2, "non-zero direction"),
])
def test_tasks_add_refuses_a_bad_start(capsys, catalog: Path, extra: list[str], code: int,
                                       why: str) -> None:
    f = catalog / "sq_good" / "object.json"
    before = f.read_bytes()
    rc, _, err = run_cli(capsys, [*ADD, *extra, "--catalog", str(catalog)])
    assert rc == code and why in _one_line(err), err
    assert f.read_bytes() == before


def test_tasks_add_accepts_a_start_on_the_bounds(capsys, catalog: Path) -> None:
    # the pad's lower edge on the table (centre 15 mm up), then its centre at the top
    for name, z in (("low", "-0.025"), ("high", "0.04")):
        rc, _, err = run_cli(capsys, [*ADD[:3], name, *ADD[4:], "--d-left", "0.1", "--z", z,
                                      "--catalog", str(catalog)])
        assert rc == 0, err


@pytest.fixture(scope="module")
def plan_doc() -> dict[str, Any]:
    return plan("square_prism/1").to_json()


@pytest.mark.parametrize(("change", "code", "field", "why"), [
    ({"d_left": -1.0}, 2, "start.state.d_left", "expected d_left > 0"),
    ({"distal": [0.0, 0.0, 0.0]}, 2, "start.state.distal", "non-zero direction"),
    ({"distal": [-1.0, 0.0, 0.0]}, 2, "start.state.distal", "along the face's normal"),
    ({"right_face": "1"}, 2, "start.state.right_face", "not the face opposite"),
    ({"d_left": 0.125}, 3, "start.state.d_left", "outside the hand's range"),
    ({"z": -0.0276}, 3, "start.state.z", "reach into the table"),
    ({"z": 0.045}, 3, "start.state.z", "past the object's top"),
    ({"z": 0.06}, 3, "start.state.z", "does not touch face"),
])
def test_simulate_refuses_a_plan_whose_start_cannot_be_held(
        capsys, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, plan_doc: dict[str, Any],
        change: dict[str, Any], code: int, field: str, why: str) -> None:
    import vftwin.twin.trial as trial

    ran: list[int] = []
    monkeypatch.setattr(trial, "run_trial", lambda *a, **k: ran.append(1) or {"fake": True})
    doc = copy.deepcopy(plan_doc)
    doc["start"]["state"].update(change)
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(doc))
    rc, _, err = run_cli(capsys, ["simulate", str(f), "--json"])
    line = _one_line(err)
    assert rc == code and field in line and why in line, err
    assert not ran  # refused before the twin starts


def test_every_shipped_task_is_still_accepted() -> None:
    ids = Catalog().task_ids()
    assert len(ids) == 25
    for tid in ids:
        p = make_problem(tid)
        p.check_start()
        doc = plan(tid).to_json()
        check_plan(doc)  # what `simulate` reads
        assert doc["status"] in ("solved", "infeasible"), tid


def test_a_pad_taller_than_the_object_may_be_centred_on_it_not_lower() -> None:
    """rectangular_prism_small/2: 20 mm tall along the hand normal, a 30 mm pad at z = 0 is
    centred on it (the paper's start); lower, the pad reaches further into the table."""
    obj, task = Catalog().task("rectangular_prism_small/2")
    s = task.start
    check_start(obj, s)
    up = StartGrasp(s.left_face, s.right_face, s.distal, s.d_left, s.d_right, 0.005)
    check_start(obj, up)  # the pad's lower edge on the table
    down = StartGrasp(s.left_face, s.right_face, s.distal, s.d_left, s.d_right, -0.001)
    with pytest.raises(InfeasibleError, match="half this 20.0 mm tall object's height"):
        check_start(obj, down)


@pytest.mark.parametrize(("z", "ok"), [(0.0, True), (0.001, True), (0.002, False),
                                     (0.003, False), (0.0049, False), (0.005, True)])
def test_a_pad_into_the_table_on_a_short_object_is_centred_on_it(z: float, ok: bool) -> None:
    """Issue 28: a 30 mm pad on the 20 mm prism reaching into the table off the object's
    centre (the twin lost the right pad at z = 2-3 mm) is refused, with both ways out."""
    obj, task = Catalog().task("rectangular_prism_small/2")
    s = task.start
    start = StartGrasp(s.left_face, s.right_face, s.distal, s.d_left, s.d_right, z)
    if ok:
        check_start(obj, start)
        return
    with pytest.raises(InfeasibleError) as e:
        check_start(obj, start)
    msg = str(e.value)
    assert "reach into the table" in msg and "inside it" in msg and "\n" not in msg
    assert "centred on it (z = 0.0000 m" in msg and "z >= 0.0050 m" in msg, msg


def test_a_measured_start_is_not_held_to_the_pad_height_rule() -> None:
    """A closed-loop re-plan starts where the object is (Problem.start_measured)."""
    from vftwin.model.hand import load_hand
    from vftwin.model.objects import Task
    from vftwin.planner.problem import Problem

    obj, _ = Catalog().task("square_prism/1")
    start = StartGrasp("4", "2", (0.0, 1.0, 0.0), 0.1, 0.1, -0.0276)
    p = Problem(obj=obj, hand=load_hand("reference"), task=Task(obj.name, "m", start, ()))
    with pytest.raises(InfeasibleError, match="reach into the table"):
        p.check_start()
    p.start_measured = True
    p.check_start()
