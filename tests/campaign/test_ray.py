"""`--executor ray` on a local Ray instance (ray.init on this machine): same trials as the pool.

Ray is the optional extra `vftwin[ray]`; without it these tests are skipped (CI installs it).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

ray = pytest.importorskip(
    "ray", reason="Ray is the optional extra: pip install 'vftwin[ray]' (CI installs it)"
)

from vftwin.campaign import CampaignConfig, load_profile, run_campaign  # noqa: E402

from . import fakes  # noqa: E402
from .realstack import SMALL_TASKS, by_pair, cli, require_real_stack, trial_lines  # noqa: E402

TESTS = Path(__file__).resolve().parents[1]


@pytest.fixture
def local_ray(monkeypatch):
    """A local Ray instance whose workers can import the test doubles."""
    path = os.pathsep.join([str(TESTS), str(TESTS.parent)])
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"PYTHONPATH": path}})  # fmt: skip
    yield
    ray.shutdown()


def test_ray_runs_the_machinery_like_the_pool(tmp_path, local_ray) -> None:
    tasks = ["a/1", "b/1", "a/segfault"]
    kw = {"trial_job": fakes.fake_trial, "plan_job": fakes.fake_plan}
    res = {}
    for ex in ("ray", "local"):
        cfg = CampaignConfig(out=tmp_path / ex, tasks=tasks, trials=2, workers=2, pool=ex,
                             noise=load_profile("default"))  # fmt: skip
        res[ex] = run_campaign(cfg, **kw)
    r, lo = by_pair(trial_lines(tmp_path / "ray")), by_pair(trial_lines(tmp_path / "local"))
    assert r.keys() == lo.keys()
    for k in r:
        if k[0] == "a/segfault":  # a crash is an error on both, with each executor's words
            assert r[k]["status"] == lo[k]["status"] == "error"
            assert "WorkerCrashedError" in r[k]["error"] and "SIGSEGV" in lo[k]["error"]
        else:
            assert r[k] == lo[k]
    assert res["ray"]["tasks"][0] == res["local"]["tasks"][0]


@pytest.mark.slow
def test_ray_gives_the_same_trials_as_the_local_pool(tmp_path) -> None:
    require_real_stack()
    out = {}
    for ex in ("local", "ray"):
        out[ex] = tmp_path / ex
        r = cli("validate", SMALL_TASKS[1], "--trials", "2", "--noise", "default",
                "--workers", "2", "--executor", ex, "--out", str(out[ex]), "--json")  # fmt: skip
        assert r.returncode == 0, r.stderr
        assert json.loads(r.stdout)["executor"] == ex
    local, ray_ = by_pair(trial_lines(out["local"])), by_pair(trial_lines(out["ray"]))
    assert local.keys() == ray_.keys() and len(local) == 2
    assert all(v["status"] == "ok" for v in local.values())
    assert local == ray_
