"""One small real atlas run: its structure, and a model-feasible sample classified as its
measured fields say."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from vftwin.atlas.run import ATLAS_SCHEMA, atlas
from vftwin.model.catalog import Catalog
from vftwin.model.hand import load_hand

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def doc():
    obj = Catalog().load("square_prism")
    return atlas([obj], load_hand("reference"), budget=2, seed=3, families=["slide"])


def test_structure(doc):
    assert doc["schema"] == ATLAS_SCHEMA and doc["budget_per_family"] == 2
    assert doc["params"]["pad_mu_high"] == load_hand("reference").mu_high  # recorded
    rec = doc["objects"]["square_prism"]
    assert set(rec["families"]) == {"slide", "all"}
    samples = rec["samples"]
    assert len(samples) == 2 and {s["model_feasible"] for s in samples} == {True, False}
    for s in samples:
        assert s["family"] == "slide" and s["primitive"].startswith("slide_")
        assert s["command"] == ("model" if s["model_feasible"] else "unchecked")
        assert (s["model_reason"] is None) == s["model_feasible"]
    fam = rec["families"]["slide"]
    assert fam["model_feasible"] + fam["model_infeasible"] + fam["not_executable"] == 2


def test_a_feasible_sample_is_classified_as_measured(doc):
    s = next(s for s in doc["objects"]["square_prism"]["samples"] if s["model_feasible"])
    out, pred, meas = s["outcome"], s["predicted_after"], s["measured_after"]
    tol = doc["tolerances"]
    faces_ok = (meas["left_face"], meas["right_face"]) == (pred["left_face"], pred["right_face"])
    within = faces_ok and not s["trial"]["dropped"] and all(
        abs(meas[k] - pred[k]) * 1e3 <= tol["d_mm"] + 1e-6 for k in ("d_left", "d_right")
    ) and abs(meas["z"] - pred["z"]) * 1e3 <= tol["z_mm"] + 1e-6 \
        and out["errors"]["deg"] <= tol["deg"]
    assert (out["twin"] == "success") == within
    if out["twin"] == "success":
        worst = max(abs(meas[k] - pred[k]) for k in ("d_left", "d_right")) * 1e3
        assert out["errors"]["d_mm"] == pytest.approx(worst, abs=2e-3)
        assert out["errors"]["z_mm"] == pytest.approx(abs(meas["z"] - pred["z"]) * 1e3, abs=2e-3)


@pytest.mark.parametrize("args,named", [(["--params", "pad_mu_hihg=1.6"], "pad_mu_hihg"),
                                        (["--family", "twirl"], "twirl")])
def test_the_tool_refuses_bad_input_in_one_line(args, named):
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "feasibility_atlas.py"),
                        "square_prism", *args, "--json"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stdout == ""
    assert named in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_an_unchecked_command_lifts_the_joint_limits():
    """A slide the joint limits refuse still has an unchecked command: the relaxed problem
    has a grasp space of its own (the two hands once shared one, whose finger angles obey
    the file hand's limits, so no such slide was ever executed)."""
    from vftwin.atlas.sampling import Lattice
    from vftwin.model.grasp import GraspState

    lat = Lattice(Catalog().load("square_prism"), load_hand("reference"))
    assert lat.relaxed.space is not lat.problem.space
    p, s0 = lat.problem, lat.problem.start
    refused = lifted = 0
    for prim in (q for q in lat.primitives if q.family == "slide"):
        for dl in (0.04, 0.07, 0.1):
            for dr in (0.05, 0.08, 0.11):
                s = GraspState(s0.grasp, dl, dr, s0.z)
                if p.angles(s) is None or prim.successor(p, s) is not None:
                    continue
                refused += 1
                assert lat.refusal(prim, s).startswith("joint limits")
                lifted += lat.unchecked(prim, lat._to_relaxed(s)) is not None
    assert refused > 0 and lifted == refused
