"""Two slips the new-user re-run found (issue 34): `simulate --noise-dir` without `--noise`
(it was silently ignored) and `next --memory FOLDER` (it left FOLDER.lock behind)."""

from __future__ import annotations

from pathlib import Path


def test_noise_dir_without_noise_is_one_line(cli, tmp_path: Path) -> None:
    plan = tmp_path / "plan.json"
    code, _, err = cli("plan", "hexagonal_prism_tall/2", "-o", plan)
    assert code == 0, err
    code, out, err = cli("simulate", plan, "--noise-dir", tmp_path)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "--noise-dir names where --noise PROFILE is looked up" in err


def test_memory_folder_is_refused_and_leaves_nothing(cli, tmp_path: Path) -> None:
    folder = tmp_path / "mem"
    folder.mkdir()
    before = sorted(p.name for p in tmp_path.iterdir())
    state = Path(__file__).parents[1] / "control" / "data" / "square_prism_2_measured.json"
    code, out, err = cli("next", "square_prism/2", "--state", state, "--memory", folder)
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert "must be a file, not a folder" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no mem.lock
