"""Noise profiles, trial seeds and the statistics, without workers."""

from __future__ import annotations

import json

import pytest

from tests.hand_spec import HAND_SPEC  # a whole hand file: the twin's values come from a Hand
from vftwin.campaign.noise import (
    PARAM_KEYS,
    load_profile,
    nominal_params,
    profile_from_json,
    profile_names,
    sample_params,
)
from vftwin.campaign.seeds import trial_seed
from vftwin.campaign.stats import group_stats, mean_std, wilson_interval
from vftwin.errors import InputError, NotFoundError

PLAN = {"hand_spec": HAND_SPEC, "object_spec": {"friction": 0.8}}


def test_trial_seeds_are_stable_and_distinct() -> None:
    a = trial_seed(0, "square_prism/1", 0)
    assert a == trial_seed(0, "square_prism/1", 0)
    seeds = {trial_seed(s, t, i) for s in (0, 1) for t in ("a/1", "a/2") for i in range(50)}
    assert len(seeds) == 200
    assert all(0 <= x < 2**31 for x in seeds)


def test_shipped_profiles_load() -> None:
    names = profile_names()
    assert {"nominal", "default", "stress"} <= set(names)
    for n in names:
        assert load_profile(n).name == n
    assert load_profile("nominal").is_nominal
    assert not load_profile("default").is_nominal


def test_nominal_values_come_from_the_plan() -> None:
    p = sample_params(load_profile("nominal"), 7, PLAN)
    assert p == nominal_params(PLAN)
    assert p["object_mu"] == 0.8 and p["pad_mu_low"] == 0.05
    assert set(p) == set(PARAM_KEYS)


def test_default_sampling_is_deterministic_and_within_bounds() -> None:
    prof = load_profile("default")
    a, b = sample_params(prof, 42, PLAN), sample_params(prof, 42, PLAN)
    assert a == b
    assert a != sample_params(prof, 43, PLAN)
    for s in range(200):
        p = sample_params(prof, s, PLAN)
        assert 0.7 <= p["pad_mu_high"] <= 1.3
        assert 0.6 * 0.05 <= p["pad_mu_low"] <= 1.6 * 0.05
        assert 0.7 * 0.8 <= p["object_mu"] <= 1.3 * 0.8
        assert len(p["grasp_offset"]) == 3 and all(abs(x) <= 0.003 for x in p["grasp_offset"])
        assert p["finger_noise"] == 0.005


def test_each_parameter_has_its_own_stream() -> None:
    full = load_profile("default")
    only_friction = load_profile("friction")
    a, b = sample_params(full, 5, PLAN), sample_params(only_friction, 5, PLAN)
    assert a["pad_mu_low"] == b["pad_mu_low"] and a["object_mu"] == b["object_mu"]
    assert b["mass_scale"] == 1.0


def test_user_profile_by_dir_and_by_path(tmp_path) -> None:
    d = {"schema": "vftwin-noise/1", "name": "mine",
         "params": {"mass_scale": {"dist": "const", "value": 2.0}}}  # fmt: skip
    (tmp_path / "mine.json").write_text(json.dumps(d))
    assert load_profile("mine", [tmp_path]).params["mass_scale"]["value"] == 2.0
    assert sample_params(load_profile(str(tmp_path / "mine.json")), 0, PLAN)["mass_scale"] == 2.0
    with pytest.raises(NotFoundError, match="known: .*default"):
        load_profile("nope")


@pytest.mark.parametrize(
    "params, msg",
    [
        ({"gravity": {"dist": "const", "value": 1}}, "params.gravity: unknown key 'gravity'"),
        ({"mass_scale": {"dist": "beta"}}, "params.mass_scale.dist: expected one of"),
        ({"mass_scale": {"dist": "uniform", "low": 2, "high": 1}}, "low <= high"),
        ({"mass_scale": {"dist": "normal", "mean": 1}}, "mass_scale.std: missing"),
        ({"grasp_offset": {"dist": "normal", "mean": 0, "std": [1, 2]}}, "list of 3"),
    ],
)
def test_bad_profiles_are_rejected(params: dict, msg: str) -> None:
    with pytest.raises(InputError, match=msg):
        profile_from_json({"schema": "vftwin-noise/1", "name": "x", "params": params}, "x.json")


def test_wilson_interval_known_values() -> None:
    lo, hi = wilson_interval(0, 5)
    assert lo == 0.0 and hi == pytest.approx(0.4345, abs=1e-4)
    lo, hi = wilson_interval(2, 10)
    assert lo == pytest.approx(0.0567, abs=1e-4) and hi == pytest.approx(0.5098, abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_group_stats_counts_errors_apart() -> None:
    ok = {"status": "ok", "overlap": {"left": 0.5, "right": 1.0}, "sim_time_s": 2.0}
    recs = [
        {**ok, "dropped": False},
        {**ok, "dropped": False, "overlap": {"left": 0.7, "right": 1.0}},
        {**ok, "dropped": True},
        {"status": "error", "error": "boom"},
    ]
    s = group_stats([{"status": "solved", "stats": {"time_s": 3.0}}], recs)
    assert (s["trials"], s["completed"], s["failures"], s["errors"]) == (4, 3, 1, 1)
    assert s["failure_rate"] == pytest.approx(1 / 3)
    assert s["overlap"]["left"]["mean"] == pytest.approx(0.6)
    assert s["overlap"]["left"]["n"] == 2
    assert s["planning_time_s"] == 3.0
    assert mean_std([1.0])["std"] == 0.0


def test_verdicts() -> None:
    from vftwin.campaign.stats import verdict

    plan = {"status": "solved"}

    def stats(dropped: int, held: list[float]) -> dict:
        ok = {"status": "ok", "dropped": False}
        recs = [{**ok, "overlap": {"left": x, "right": x}} for x in held]
        recs += [{"status": "ok", "dropped": True}] * dropped
        return group_stats([plan], recs)

    # two drop-free trials: the failure rate's 95 % upper bound is 66 %, not trust
    assert verdict(stats(0, [0.9, 0.6]), plan) == "check"
    assert verdict(stats(0, [0.9, 0.6] * 5), plan) == "trust"  # 10 trials: bound 28 % < 30 %
    assert verdict(stats(0, [0.9, 0.6] * 5), plan, trust_max_failure=0.25) == "check"
    assert verdict(stats(0, [0.9, 0.4] * 5), plan) == "check"  # a trial ends below 50 %
    assert verdict(stats(1, [0.9, 0.9]), plan) == "check"
    assert verdict(stats(2, [0.9, 0.9]), plan) == "avoid"  # 50 % dropped
    assert verdict(stats(0, [0.1, 0.2]), plan) == "avoid"  # misses the goal
    assert verdict(stats(0, []), plan) == "untested"
    assert verdict(stats(0, [1.0]), {"status": "infeasible"}) == "no plan"
    assert verdict(stats(0, [1.0]), None) == "no plan"


def test_one_trial_is_never_trust_and_the_verdict_states_its_interval() -> None:
    from vftwin.campaign.stats import check_trust_max_failure, summarise, trials_for_trust

    plan = {"status": "solved", "steps": [], "totals": {"overlap": {"left": 1, "right": 1}}}
    held = {"status": "ok", "dropped": False, "overlap": {"left": 1.0, "right": 1.0}}
    one = summarise(
        {"tasks": ["a/1"]}, {"a/1": plan}, [{**held, "task": "a/1", "trial": 0, "seed": 0}]
    )
    row = one["tasks"][0]
    assert row["verdict"] == "check"
    assert "0/1 dropped" in row["verdict_basis"] and "0-79 %" in row["verdict_basis"]
    assert "more trials" in row["verdict_basis"]
    assert one["verdict_rule"]["trust_max_failure"] == 0.3
    loose = summarise(
        {"tasks": ["a/1"]},
        {"a/1": plan},
        [{**held, "task": "a/1", "trial": 0, "seed": 0}],
        trust_max_failure=0.99,
    )
    assert loose["tasks"][0]["verdict"] == "trust"  # the threshold decides: 79 % < 99 %
    assert trials_for_trust(0.3) == 9 and trials_for_trust(0.2) == 16
    for bad in (0.0, 1.5, float("nan"), -0.1):
        with pytest.raises(ValueError):
            check_trust_max_failure(bad)


def test_each_task_reports_predicted_success_beside_the_share_held() -> None:
    """Issue 32: a plan's predicted success (its totals, vftwin/risk) beside the measured
    share of its trials held, per task, in the summary and the report's table."""
    from vftwin.campaign.report import TASK_COLUMNS, task_cells
    from vftwin.campaign.stats import summarise

    plan = {
        "status": "solved",
        "steps": [],
        "totals": {"overlap": {"left": 1, "right": 1}, "predicted_success": 0.65},
    }
    ok = {"status": "ok", "dropped": False, "overlap": {"left": 1.0, "right": 1.0}}
    recs = [{**ok, "task": "a/1", "trial": i, "seed": i} for i in range(3)]
    recs.append({"status": "ok", "dropped": True, "task": "a/1", "trial": 3, "seed": 3})
    row = summarise({"tasks": ["a/1"]}, {"a/1": plan}, recs)["tasks"][0]
    assert row["predicted_success"] == 0.65 and row["failure_rate"] == 0.25
    cell = task_cells(row)[TASK_COLUMNS.index("Success pred./held")]
    assert cell == "0.65 / 0.75"
    old = summarise({"tasks": ["a/1"]}, {"a/1": {**plan, "totals": {}}}, [])["tasks"][0]
    assert task_cells(old)[TASK_COLUMNS.index("Success pred./held")] == "– / –"


def test_the_report_recomputes_a_stale_plan_files_predicted_success(
    tmp_path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A plan file keeps the predicted success of the model it was planned with; the report's
    predicted-against-measured column is the installed model's (as the closed loop reads a
    plan), with the file's value beside it. Without a model for the hand: the file's."""
    import copy

    import vftwin.risk.cost as cost
    from vftwin.campaign.report import TASK_COLUMNS, task_cells
    from vftwin.campaign.stats import summarise
    from vftwin.campaign.store import CampaignStore
    from vftwin.planner.api import plan

    fresh = plan("square_prism/1").to_json()
    assert 0.2 < fresh["totals"]["predicted_success"] < 0.99
    stale = copy.deepcopy(fresh)
    for s in stale["steps"]:
        s["predicted_success"] = 0.5
    stale["totals"]["predicted_success"] = 0.5 ** len(stale["steps"])
    store = CampaignStore(tmp_path)
    store.save_plan("square_prism/1", stale)  # an old campaign folder's plan file
    old = store.load_plan("square_prism/1")
    assert old is not None and old["totals"]["predicted_success"] < 0.1
    ok = {"status": "ok", "dropped": False, "overlap": {"left": 1.0, "right": 1.0}}
    recs = [{**ok, "task": "square_prism/1", "trial": i, "seed": i} for i in range(4)]
    settings = {"tasks": ["square_prism/1"]}
    row = summarise(settings, {"square_prism/1": old}, recs)["tasks"][0]
    want = fresh["totals"]["predicted_success"]
    assert row["predicted_success"] == pytest.approx(want, abs=1e-5)
    assert row["planned_success"] == stale["totals"]["predicted_success"]
    assert row["predicted_success_from"] == "installed model"
    cell = task_cells(row)[TASK_COLUMNS.index("Success pred./held")]
    assert cell == f"{want:.2f} / 1.00"
    monkeypatch.setattr(cost, "find_success_model", lambda hand: None)
    row = summarise(settings, {"square_prism/1": old}, recs)["tasks"][0]
    assert row["predicted_success"] == stale["totals"]["predicted_success"]
    assert row["predicted_success_from"] == "plan file"
