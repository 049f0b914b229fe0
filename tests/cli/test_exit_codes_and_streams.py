"""Issue 34: --resume of nothing, a mismatched --resume, Ctrl-C in a campaign, wrong output
suffixes, --gui without a display, --tolerance above 1: one `error:` line each, non-zero exit."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.planner.helpers import one_error, run_cli
from vftwin.campaign.store import CampaignStore, brief, conflict_text
from vftwin.errors import InputError


def test_resume_of_a_missing_folder_is_an_error(capsys, tmp_path: Path) -> None:
    missing = tmp_path / "nope"
    line = one_error(capsys, ["validate", "square_prism/1", "--out", str(missing), "--resume"])
    assert "does not exist" in line and "without --resume" in line
    assert not missing.exists()
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "holds no campaign" in one_error(
        capsys, ["validate", "--out", str(empty), "--resume"])


def test_mismatched_resume_names_values_not_raw_json(tmp_path: Path) -> None:
    st = CampaignStore(tmp_path)
    tasks = [f"obj{i}/task_with_a_long_name_{i}" for i in range(40)]
    st.start({"tasks": tasks, "trials": 2, "seed": 0, "arm": "panda",
              "noise": {"schema": "vftwin-noise/1", "name": "n", "params": {}},
              "planner": {"weight": 1.0}}, resume=False)
    with pytest.raises(InputError) as e:
        st.start({"tasks": ["square_prism/1"], "trials": 2}, resume=True)
    msg = str(e.value)
    assert "different 'tasks'" in msg and "asked 1: square_prism/1" in msg
    assert "on disk 40: obj0/task_with_a_long_name_0" in msg and "and 37 more" in msg
    assert '["' not in msg and "drop that option" in msg
    assert brief("x" * 100).endswith("...") and len(brief("x" * 100)) == 60
    assert conflict_text({"weight": 2.0}, {"weight": 1.0}) == "weight: asked 2.0, on disk 1.0"


def test_ctrl_c_in_a_campaign_prints_the_resume_hint(capsys, tmp_path: Path, monkeypatch) -> None:
    import vftwin.campaign

    def interrupted(*a, **k):  # noqa: ANN002, ANN003, ANN202
        raise KeyboardInterrupt

    monkeypatch.setattr(vftwin.campaign, "run_campaign", interrupted)
    out = tmp_path / "c"
    rc, _, err = run_cli(capsys, ["validate", "square_prism/1", "--trials", "1", "--out",
                                  str(out), "--workers", "1"])
    assert rc == 130
    lines = err.strip().splitlines()
    assert lines[-1] == (f"interrupted: the finished trials are kept in {out}; "
                         f"`vftwin validate --out {out} --resume` runs the rest")
    assert not any(x.startswith("interrupted") for x in lines[:-1])


def test_view_output_must_be_html(capsys, tmp_path: Path) -> None:
    target = tmp_path / "x.png"
    line = one_error(capsys, ["view", "square_prism", "-o", str(target)])
    assert "*.html" in line and "objects render" in line
    assert not target.exists()




@pytest.fixture(scope="module")
def plan_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from vftwin.planner.api import plan
    from vftwin.storage import atomic_write_json

    p = tmp_path_factory.mktemp("plan") / "plan.json"
    atomic_write_json(p, plan("square_prism/1", time_limit=60).to_json())
    return p


def test_gif_must_be_gif(capsys, tmp_path: Path, plan_file: Path) -> None:
    target = tmp_path / "x.png"
    line = one_error(capsys, ["simulate", str(plan_file), "--gif", str(target)])
    assert "*.gif" in line
    assert not target.exists()


def test_gui_without_a_display_is_one_line(capsys, plan_file: Path, monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    rc, out, err = run_cli(capsys, ["simulate", str(plan_file), "--gui"])
    assert rc == 2 and out == ""
    assert err.strip().splitlines() == [
        "error: --gui needs a display, and this machine has none (DISPLAY is not set): use "
        "--gif FILE.gif, or `vftwin view` on the trial"]


def test_gate_tolerance_above_one_is_an_error(capsys, plan_file: Path) -> None:
    line = one_error(capsys, ["simulate", str(plan_file), "--gate", "--tolerance", "10"])
    assert "fraction in [0, 1]" in line and "did you mean 10 %? pass 0.1" in line
