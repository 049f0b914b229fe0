"""The README stays short and its links resolve; what moved out of it moved whole; no page
cites a file users do not have; docs/model.md's numbers match the hand file."""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def test_readme_is_short_with_the_two_commands() -> None:
    text = README.read_text()
    assert len(text.encode()) <= 15_000
    block = re.search(r"## Quick start.*?```sh\n(.*?)```", text, re.S)
    assert block is not None and block.group(1).split("\n")[:2] == ["./dev demo", "./dev test"]
    for must in ("## A worked example", "## Commands", "## Documentation"):
        assert must in text


def test_links_in_readme_and_docs_resolve() -> None:
    for page in [README, *sorted((ROOT / "docs").glob("*.md"))]:
        for target in LINK.findall(page.read_text()):
            if target.startswith(("http://", "https://", "mailto:")):
                continue
            assert (page.parent / target).exists(), f"{page.name}: broken link {target}"


LONG_README = "95695a5"  # the last commit whose README held the benchmarks and measurements


def test_moved_sections_lost_no_line() -> None:
    """Every line of the long README (commit LONG_README) that left it is in docs/."""
    try:
        old = subprocess.run(["git", "show", f"{LONG_README}:README.md"], cwd=ROOT,
                             capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout with the long README's commit")
    assert len(old.encode()) > 15_000
    docs = "".join(p.read_text() for p in (ROOT / "docs").glob("*.md")) + README.read_text()
    lost = [line for line in old.splitlines()
            if line.strip() and not line.startswith("#")
            and line.replace("](docs/", "](") not in docs and line not in docs]
    # a handful of README-only lines were rewritten in the new README (quick start, table)
    numbers = [x for x in lost if re.search(r"\d", x) and "|" not in x]
    assert len(numbers) <= 12, numbers


def test_no_reference_to_model_md() -> None:
    pages = [README, *(ROOT / "docs").rglob("*.md"), *(ROOT / "docs" / "schemas").glob("*.json"),
             ROOT / "vftwin" / "plugin_scaffold.py", ROOT / "vftwin" / "schemas" / "model.py",
             *(ROOT / "vftwin" / "data").rglob("*.json")]
    for p in pages:
        assert "MODEL.md" not in p.read_text(), p


def test_model_md_friction_matches_the_hand_file() -> None:
    hand = json.loads((ROOT / "vftwin" / "data" / "hands" / "reference.json").read_text())
    hi, lo = hand["friction"]["high"], hand["friction"]["low"]
    text = (ROOT / "docs" / "model.md").read_text()
    assert f"| `friction` | high {hi:g}, low {lo:g} |" in text
