"""Seeded fuzzing of the four files a user hands vftwin: object, hand, plan, noise profile.

Mutations come from the JSON Schemas in docs/schemas/ (tests/schemas/mutate.py). Each runs
through the real CLI, in-process (a handful also in a subprocess): it exits 0 only if the
input is valid, otherwise 2 with one line naming the field; never a traceback or an
"internal error", and no file is changed. `pytest -s` prints the counts.
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import pytest

from tests.schemas.conftest import snapshot
from tests.schemas.mutate import (
    Mutation,
    duplicate_key,
    field_mutations,
    file_mutations,
    sample,
)

ROOT = Path(__file__).resolve().parents[2]
SCHEMAS = ROOT / "docs" / "schemas"
SEED = 16
PER_FILE = {"object": 160, "plan": 160, "hand": 70, "noise": 70}
COUNTS: Counter[str] = Counter()


def schema(name: str) -> dict[str, Any]:
    return json.loads((SCHEMAS / name).read_text())


def check(m: Mutation, code: int, err: str, before: dict, after: dict) -> None:
    """The contract for one mutated input."""
    where = f"[{m.what}] exit {code}: {err.strip()[:300]}"
    assert code in (0, 2), where
    assert "Traceback" not in err and "internal error" not in err, where
    assert before == after, f"[{m.what}] a file changed"
    if m.expect == "valid":
        assert code == 0, where
    elif m.expect == "invalid":
        assert code == 2, where
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), where
        flat = err.replace(": ", ".")  # "plan.json: object_spec: faces.1" names object_spec.faces.1
        if m.path and m.expect == "invalid":
            assert m.path in flat, f"the error does not name {m.path}: {where}"


def run_all(muts: list[Mutation], target: Path, run, watch: Path, restore: bytes | None = None,
            kind: str = "") -> int:
    """Run every mutation; how many exited 0."""
    ok = 0
    for m in muts:
        target.write_bytes(m.data())
        before = snapshot(watch)
        code, _, err = run()
        after = snapshot(watch)
        if restore is not None and code == 0:  # a valid hand adds its task: put the file back
            after = before
            (watch / "square_prism" / "object.json").write_bytes(restore)
        check(m, code, err, before, after)
        COUNTS[f"{kind} total"] += 1
        COUNTS[f"{kind} {m.expect}->{code}"] += 1
        ok += code == 0
    return ok


def test_object_mutations(cli, catalog: Path) -> None:
    f = catalog / "square_prism" / "object.json"
    text = f.read_text()
    doc = json.loads(text)
    rng = random.Random(SEED)
    valid = {"description", "volume", "center_of_mass", "inertia", "mesh", "shape",
             "shape.round_edges", "shape.note"} | {f"tasks.{t}.reference" for t in doc["tasks"]}
    valid |= {f"tasks.{t}.start.right_face" for t in doc["tasks"]}
    muts = sample(field_mutations(doc, schema("object.schema.json"), valid),
                  PER_FILE["object"], rng)
    muts += file_mutations(text, rng)
    muts += [duplicate_key(doc, ("faces",), "1"), duplicate_key(doc, (), "mass"),
             duplicate_key(doc, ("regions",), "goal1_f1")]
    run_all(muts, f, lambda: cli("objects", "show", "square_prism", "--catalog", catalog,
                                 "--json"), catalog, kind="object")


def test_hand_mutations(cli, catalog: Path, tmp_path: Path) -> None:
    text = (ROOT / "vftwin" / "data" / "hands" / "reference.json").read_text()
    doc = json.loads(text)
    rng = random.Random(SEED + 1)
    muts = sample(field_mutations(doc, schema("hand.schema.json"), {"name", "description"}),
                  PER_FILE["hand"], rng)
    muts += file_mutations(text, rng)
    muts.append(duplicate_key(doc, (), "d_max"))
    hand = tmp_path / "hand.json"
    original = (catalog / "square_prism" / "object.json").read_bytes()

    def run() -> tuple[int, str, str]:
        return cli("tasks", "add", "square_prism", "fz", "--left-face", "4", "--distal", "0,1,0",
                   "--d-left", "0.1", "--d-right", "0.1", "--goal", "goal1_f1", "--hand", hand,
                   "--catalog", catalog)

    run_all(muts, hand, run, catalog, restore=original, kind="hand")


@pytest.fixture(scope="module")
def plan_doc() -> dict[str, Any]:
    from vftwin.planner.api import plan

    return plan("square_prism/1").to_json()  # no dict shared by two steps


def test_plan_mutations(cli, plan_doc: dict[str, Any], tmp_path: Path,
                        monkeypatch: pytest.MonkeyPatch) -> None:
    import vftwin.twin.trial as trial
    from vftwin.schemas import PlanFile

    ran: list[int] = []

    def fake_trial(plan: Any, **_: Any) -> dict[str, Any]:
        assert isinstance(plan, PlanFile)  # checked once, before the twin would start
        ran.append(len(plan.steps))
        return {"fake": True}

    monkeypatch.setattr(trial, "run_trial", fake_trial)
    text = json.dumps(plan_doc, indent=1) + "\n"
    rng = random.Random(SEED + 2)
    valid = {"message", "constraints", "stats", "totals", "strategy", "heuristic", "weight",
             "resolution", "hand", "task", "object_spec.description", "object_spec.volume",
             "hand_spec.description"}
    valid |= {f"steps.{i}.{k}" for i in range(len(plan_doc["steps"]))
              for k in ("family", "cost", "snap")}
    muts = sample(field_mutations(plan_doc, schema("plan.schema.json"), valid),
                  PER_FILE["plan"], rng)
    muts += file_mutations(text, rng)
    muts.append(duplicate_key(plan_doc, ("steps", 0), "index"))
    # issue 14's and issue 12's additions are accepted
    extra = json.loads(text)
    extra["steps"][0]["snap"] = {"d_left": 0.0, "d_right": 0.001, "z": 0.0}
    extra["steps"][0]["params"] = {"any": ["json", 1, {"x": None}]}
    extra["steps"][0]["family"] = "my_plugin_family"
    extra["stats"]["lattice"] = {"states": 10}
    muts.append(Mutation("snap, params, stats added", "", "valid", doc=extra))
    plan_file = tmp_path / "plan.json"
    ok = run_all(muts, plan_file, lambda: cli("simulate", plan_file, "--json"), tmp_path,
                 kind="plan")
    assert len(ran) == ok > 0  # the twin started exactly for the plans accepted


def test_noise_mutations(cli, catalog: Path, tmp_path: Path,
                         monkeypatch: pytest.MonkeyPatch) -> None:
    import vftwin.campaign as campaign

    monkeypatch.setattr(campaign, "run_campaign", lambda cfg, **kw: {"fake": True})
    text = (ROOT / "vftwin" / "data" / "noise" / "default.json").read_text()
    doc = json.loads(text)
    rng = random.Random(SEED + 3)
    valid = {"description"} | {f"params.{k}" for k in doc["params"]}
    valid |= {f"params.{k}.clip" for k in doc["params"]}
    valid |= {f"params.{k}.relative" for k in doc["params"]}
    muts = sample(field_mutations(doc, schema("noise.schema.json"), valid), PER_FILE["noise"], rng)
    muts += file_mutations(text, rng)
    muts.append(duplicate_key(doc, ("params",), "pad_mu_high"))
    noise = tmp_path / "noise.json"
    run_all(muts, noise, lambda: cli("validate", "square_prism/1", "--noise", noise, "--out",
                                     tmp_path / "campaign", "--catalog", catalog, "--json"),
            catalog, kind="noise")


def test_huge_files_are_refused_naming_the_limit(cli, catalog: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    f = catalog / "square_prism" / "object.json"
    doc = json.loads(f.read_text())
    doc["description"] = "x" * (3 * 2**20)
    f.write_text(json.dumps(doc))
    monkeypatch.setenv("VFTWIN_MAX_FILE_MB", "2")
    code, _, err = cli("objects", "show", "square_prism", "--catalog", catalog)
    assert code == 2 and "larger than the limit of 2 MB" in err and "object.json" in err
    monkeypatch.delenv("VFTWIN_MAX_FILE_MB")
    code, _, err = cli("objects", "show", "square_prism", "--catalog", catalog)
    assert code == 2 and "description: expected at most 1000000 characters" in err, err


def test_a_few_mutations_in_a_subprocess(catalog: Path, tmp_path: Path,
                                         plan_doc: dict[str, Any]) -> None:
    """The same contract through the installed entry point, with a real stderr."""
    env = {**os.environ, "VFTWIN_PLUGINS": "none"}
    obj = json.loads((catalog / "square_prism" / "object.json").read_text())
    bad_obj = json.loads(json.dumps(obj))
    bad_obj["tasks"]["1"]["start"]["d_left"] = "abc"
    (catalog / "square_prism" / "object.json").write_text(json.dumps(bad_obj))
    bad_plan = json.loads(json.dumps(plan_doc))
    bad_plan["steps"][0]["pads"]["left"] = "medium"
    (tmp_path / "plan.json").write_text(json.dumps(bad_plan))
    (tmp_path / "latin1.json").write_bytes(b'{"schema": "vftwin-plan/1", "object": "\xe9"}')
    cases = [
        (["objects", "show", "square_prism", "--catalog", str(catalog)],
         "tasks.1.start.d_left: expected a finite number of metres"),
        (["simulate", str(tmp_path / "plan.json")],
         "steps.0.pads.left: expected 'high' or 'low', got 'medium'"),
        (["simulate", str(tmp_path / "latin1.json")], "not UTF-8 text"),
    ]
    for argv, msg in cases:
        p = subprocess.run([sys.executable, "-m", "vftwin.cli.main", *argv], capture_output=True,
                           text=True, env=env, timeout=120)
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2, p.stderr
        assert len(lines) == 1 and msg in lines[0], p.stderr
        assert "Traceback" not in p.stderr


def teardown_module() -> None:
    if COUNTS:
        print("\nfuzz counts:", json.dumps(dict(sorted(COUNTS.items()))))
