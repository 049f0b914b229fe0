"""docs/first-object.md, followed step by step: every `vftwin` line of its ```sh blocks runs, in
order, with the exit code it states (`# exit N`, else 0), in a scratch folder and catalog."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from tests.planner.helpers import run_cli
from vftwin.model.catalog import ENV_DATA_DIR

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "first-object.md"
BLOCK = re.compile(r"^```sh\n(.*?)^```", re.M | re.S)
EXIT = re.compile(r"\s+#\s*exit\s+(\d+)\s*$")


def tutorial_steps(text: str) -> list[tuple[list[str], int]]:
    """(argv without `vftwin`, expected exit code) of every command, in the doc's order."""
    steps = []
    for block in BLOCK.findall(text):
        for line in block.splitlines():
            line = line.strip()
            if not line:
                continue
            m = EXIT.search(line)
            code = int(m.group(1)) if m else 0
            argv = shlex.split(EXIT.sub("", line))
            assert argv[0] == "vftwin", f"a tutorial line that is no vftwin command: {line}"
            steps.append((argv[1:], code))
    return steps


def test_the_doc_has_the_steps_it_promises() -> None:
    steps = tutorial_steps(DOC.read_text())
    commands = [" ".join(a[:2]) for a, _ in steps]
    for must in ("objects new", "regions add", "tasks add", "plan my_box/roll_up", "simulate",
                 "validate my_box/roll_up", "objects edit"):
        assert any(c.startswith(must) for c in commands), must
    assert any(code == 2 for _, code in steps)  # the mistakes are shown too


def test_tutorial_runs_step_by_step(capsys, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                    ) -> None:
    monkeypatch.setenv(ENV_DATA_DIR, str(tmp_path / "userdata"))
    monkeypatch.delenv("VFTWIN_CATALOG", raising=False)
    monkeypatch.chdir(tmp_path)
    for argv, expected in tutorial_steps(DOC.read_text()):
        rc, out, err = run_cli(capsys, argv)
        shown = "vftwin " + shlex.join(argv)
        assert rc == expected, f"{shown}: exit {rc}, expected {expected}\n{out}\n{err}"
        if expected:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("error: "), (shown, err)
        if argv[:1] == ["simulate"]:
            assert "gate: PASSED" in out
    assert (tmp_path / "plan.json").is_file() and (tmp_path / "my_box.png").is_file()
    assert (tmp_path / "campaign" / "report.md").is_file()
    assert not (tmp_path / "userdata" / "objects" / "my_box").exists()  # removed at the end
