"""Twin executors through the plugin system: every primitive brings its own, the twin core names
none, executors read the step's command, and a missing one is named before PyBullet starts."""

from __future__ import annotations

import io
import json
import re
import tokenize
from dataclasses import dataclass
from pathlib import Path

import pytest

import vftwin
from tests.planner.helpers import run_cli, run_json
from vftwin.errors import PluginError
from vftwin.model.catalog import Catalog
from vftwin.model.hand import load_hand
from vftwin.planner.api import make_problem, plan
from vftwin.planner.problem import build_problem, family_costs
from vftwin.plugin_types import StepExecutor
from vftwin.plugins import (
    BUILTIN_PLUGINS,
    BUILTIN_TWIN_PLUGINS,
    KINDS,
    check_executors,
    missing_executors,
    plan_stats,
    registry,
    twin_registry,
)
from vftwin.schemas.plan import StepCommand

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE_PRIMITIVES = ("hold", "regrasp_ccw", "regrasp_cw")


def test_every_builtin_primitive_has_a_planner_half_and_a_twin_half():
    """The planner halves register the eleven primitives, the twin halves their executors (by
    path into twin_executors.py, the palm's into palm_executor.py); the twin registry holds
    the executors and nothing else."""
    reg, twin = registry(), twin_registry()
    assert len(reg.names("primitive")) == 11
    palm = {"palm_widen", "palm_narrow"}
    assert set(reg.names("executor")) == set(reg.names("primitive"))
    for name, e in reg.entries["primitive"].items():
        assert e.module in BUILTIN_PLUGINS
        ex = reg.entries["executor"][name]
        assert ex.module in BUILTIN_TWIN_PLUGINS and ex.source == "builtin"
        where = "palm_executor" if name in palm else "twin_executors"
        assert ex.obj.run.startswith(f"vftwin.plugins_builtin.{where}:")
        assert twin.entries["executor"][name] == ex
    assert all(not twin.entries[k] for k in KINDS if k != "executor")
    assert vftwin.hookimpl is vftwin.hookspecs.hookimpl


def _code_tokens(path: Path) -> list[str]:
    """The module's strings and names (comments and layout left out)."""
    toks = tokenize.generate_tokens(io.StringIO(path.read_text()).readline)
    return [t.string for t in toks if t.type in (tokenize.STRING, tokenize.NAME)]


def test_the_twin_core_names_no_primitive():
    names = set(registry().names("primitive")) | set(EXAMPLE_PRIMITIVES)
    compound = [n for n in names if "_" in n]
    simple = [n for n in names if "_" not in n]  # "pivot", "hold": only a literal names them
    core = sorted((ROOT / "vftwin" / "twin").glob("*.py"))
    assert any(p.name == "executor.py" for p in core)
    for path in core:
        text = path.read_text()
        for n in compound:
            assert not re.search(rf"\b{n}\b", text), f"{path.name} names {n}"
        for tok in _code_tokens(path):
            if tok[:1] in "\"'":
                assert tok.strip("\"'") not in simple, f"{path.name} names {tok}"


def _command(**kw) -> StepCommand:
    """A step command: slide-like pads and control unless `kw` says otherwise."""
    doc = {"pads": {"left": "high", "right": "low"},
           "control": {"left": "position", "right": "torque"},
           "finger_angles": {"left": 2.0, "right": 1.0}, **kw}
    return StepCommand.model_validate(doc)


def test_direction_and_alignment_come_from_the_command():
    from vftwin.plugins_builtin.twin_executors import _turns_ccw
    from vftwin.twin.measure import model_align

    pos_tq = {"left": "position", "right": "torque"}
    tq_pos = {"left": "torque", "right": "position"}
    assert _turns_ccw(_command(rotation={"angle": 0.5}, control=pos_tq))
    assert not _turns_ccw(_command(rotation={"angle": -0.5}, control=tq_pos))
    assert _turns_ccw(_command(control=tq_pos))
    assert not _turns_ccw(_command(control=pos_tq))
    slide = _command(slide={"finger": "left", "distance": 0.005},
                     pads={"left": "low", "right": "high"})
    assert model_align(slide) == "right"
    assert model_align(_command(slide={"finger": "right", "distance": 0.005})) == "left"
    assert model_align(_command(rotation={"angle": 1.0}, control=tq_pos)) == "right"
    assert model_align(_command(rotation={"angle": 1.0}, control=pos_tq)) == "left"
    assert model_align(_command(pads={"left": "low", "right": "low"})) == "left"
    assert model_align(None) == "left"


def test_a_third_party_command_reaches_its_executor_as_a_record():
    """A primitive's own data (`params`, an open mapping) and a custom arm motion survive
    the plan check and reach the executor on the typed step; an undeclared key is refused."""
    from vftwin.errors import InputError
    from vftwin.schemas.plan import CustomArm, PlanStep
    from vftwin.schemas.validate import parse

    doc = plan("square_prism/1").to_json()
    step = dict(doc["steps"][0], primitive="spin",
                arm={"motion": "custom", "table_contact": True, "description": "a spin"},
                params={"turns": 2, "speed": {"rad_s": 0.5}, "mode": "fast"})
    rec = parse(PlanStep, step, "step")
    assert isinstance(rec.arm, CustomArm) and rec.arm.table_contact is True
    assert rec.params == {"turns": 2, "speed": {"rad_s": 0.5}, "mode": "fast"}
    seen = []
    reg = twin_registry()  # the conftest rebuilds it after the test
    reg.add("executor", StepExecutor("spin", lambda twin, s: seen.append(s)),
            "vftwin-spin 0.1 (entry point spin)", "spin")
    from vftwin.twin.executor import execute_step

    class Twin:
        planned_angles = None

    twin = Twin()
    execute_step(twin, rec)  # type: ignore[arg-type]
    assert seen == [rec] and seen[0].params["speed"] == {"rad_s": 0.5}
    assert twin.planned_angles == rec.finger_angles
    with pytest.raises(InputError, match="turns"):
        parse(PlanStep, dict(step, turns=2), "step")


@dataclass(frozen=True)
class Teleport:
    name: str = "teleport"
    family: str = "teleport"
    reference_cost: float = 7.0
    per_metre: bool = False

    def cost(self, problem):
        return problem.step_costs[self.family]

    def successor(self, problem, state):
        return None

    def command(self, problem, before, after):
        return {}


def test_each_primitive_states_its_family_cost():
    prims = [*registry().all("primitive"), Teleport()]
    c = family_costs(prims, 0.005)
    assert c == {"slide": 1.0, "rotate": 3.0, "move": 10.0, "pivot": 25.0, "palm": 2.0,
                 "teleport": 7.0}
    half = family_costs(prims, 0.0025, {"rotate": 4.0})
    assert half["slide"] == 0.5 and half["move"] == 5.0 and half["rotate"] == 4.0
    assert half["teleport"] == 7.0 and half["pivot"] == 25.0


def test_a_primitive_without_a_cost_is_named():
    reg = registry()  # the conftest rebuilds it after the test

    @dataclass(frozen=True)
    class NoCost(Teleport):
        name: str = "nocost"
        family: str = "nocost"
        reference_cost: None = None

    reg.add("primitive", NoCost(), "vftwin-nocost 0.1 (entry point nocost)", "nocost")
    obj, task = Catalog().task("square_prism/1")
    with pytest.raises(PluginError, match="primitive 'nocost' .*vftwin-nocost.* states no cost"):
        build_problem(obj, task, load_hand("reference"), reg=reg)


def test_unfold_checks_the_assumptions_its_admissibility_rests_on():
    p = make_problem("square_prism/1")
    cons = [c.name for c in p.constraints]
    st = plan_stats(p.primitives, cons, "unfold", [])
    assert st["heuristic_admissible"] and st["heuristic_assumptions_unmet"] == []
    st = plan_stats([*p.primitives, Teleport()], cons, "unfold", [])
    assert not st["heuristic_admissible"]
    assert "'teleport' has family 'teleport'" in st["heuristic_assumptions_unmet"][0]
    assert plan_stats([Teleport()], cons, "paper", [])["heuristic_assumptions_unmet"] == []
    assert plan_stats([Teleport()], cons, "zero", [])["heuristic_admissible"] is True
    assert not plan_stats([Teleport(reference_cost=-1.0)], cons, "zero", [])["heuristic_admissible"]
    assert plan("square_prism/3").stats["heuristic_admissible"] is True


def test_disable_constraint_is_general_and_repeatable(capsys, tmp_path):
    out = tmp_path / "p.json"
    rc, _, _ = run_cli(capsys, ["plan", "square_prism/3", "--disable-constraint",
                                "nothing_after_pivot", "--disable-constraint",
                                "min_contact_area", "-o", str(out)])
    assert rc == 0
    # the default physics model's own constraints stay on
    assert json.loads(out.read_text())["constraints"] == [
        "workspace", "roll_friction", "roll_joint_limits", "roll_engagement",
        "pivot_engagement", "pivot_tipping", "pivot_finger_skew", "slide_finger_skew",
        "move_tipping",
        "slide_chain_switch", "slide_spin", "slide_wedge", "slide_bearing"]
    rc, _, err = run_cli(capsys, ["plan", "square_prism/3", "--disable-constraint", "nope"])
    assert rc == 2 and "no constraint named 'nope'" in err
    rc, _, err = run_cli(capsys, ["plan", "square_prism/3", "--allow-after-pivot"])
    assert rc == 2 and "--allow-after-pivot" in err  # gone: a usage error


def test_plugins_list_shows_each_primitives_executor(capsys):
    rc, doc = run_json(capsys, ["plugins", "list"])
    assert rc == 0
    prims = [p for p in doc["plugins"] if p["kind"] == "primitive"]
    assert len(prims) == 11 and all(p["executor"] and p["executor_source"] == "builtin"
                                   for p in prims)
    assert {p["name"]: p["reference_cost"] for p in prims}["pivot"] == 25.0
    unfold = next(p for p in doc["plugins"] if p["name"] == "unfold")
    assert unfold["admissible"] and unfold["assumptions_unmet"] == []


def test_a_missing_executor_is_named_with_its_plugin():
    rec = plan("square_prism/1")
    steps = [s.model_copy(update={"primitive": name})
             for s, name in zip(rec.steps, ["spin", "flip"], strict=False)]
    sources = {"spin": "vftwin-spin 1.0 (entry point spin)"}
    doc = rec.model_copy(update={"steps": [*steps, *rec.steps[2:]],
                                 "stats": {**rec.stats, "primitive_sources": sources}})
    assert missing_executors([s.primitive for s in doc.steps], sources) == [
        ("spin", "vftwin-spin 1.0 (entry point spin)"),
        ("flip", "a plugin that is not installed here")]
    with pytest.raises(PluginError, match=r"no executor for primitive 'spin' \(and 1 more: "
                                          r"flip\); install the plugin .*vftwin-spin 1.0"):
        check_executors(doc)
