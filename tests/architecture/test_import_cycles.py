"""No import cycle among vftwin's modules at module level (tools/import_cycles.py), none of the
run-time cycles issue 30 named, and the tool finds each kind on a synthetic tree."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _tool():
    spec = importlib.util.spec_from_file_location(
        "import_cycles", ROOT / "tools" / "import_cycles.py"
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["import_cycles"] = mod  # dataclass-free, but keep it importable by name
    spec.loader.exec_module(mod)
    return mod


def test_no_import_cycle_between_modules() -> None:
    """None at module level, and none through imports inside functions either (the last,
    model.grasp -> model.objects -> model.start_checks -> model.grasp, went when the face rules
    moved below them: vftwin/model/face_rules.py)."""
    found = _tool().cycles()
    assert found["module_level"] == [], found["module_level"]
    assert found["with_lazy"] == [], found["with_lazy"]


def test_the_run_time_cycles_of_issue_30_are_gone() -> None:
    """planner.problem <-> planner.reuse, twin.trial <-> twin.placement (run_trial ->
    run_set_up -> run_trial: the trial passes itself in), campaign <-> control (the caller
    passes the closed-loop job in), counting imports inside functions."""
    mods = {m for c in _tool().cycles()["with_lazy"] for m in c}
    for pair in (
        ("vftwin.planner.problem", "vftwin.planner.reuse"),
        ("vftwin.twin.trial", "vftwin.twin.placement"),
        ("vftwin.campaign.runner", "vftwin.control.closed_loop"),
    ):
        assert not set(pair) <= mods, pair
    _, lazy = _tool().graphs()
    assert not any(
        m.startswith("vftwin.control")
        for m in set().union(*(lazy[m] for m in lazy if m.startswith("vftwin.campaign")))
    )


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp_path / "pkg"


def test_the_tool_tells_the_kinds_apart(tmp_path: Path) -> None:
    pkg = _tree(
        tmp_path,
        {
            "pkg/__init__.py": "",
            "pkg/a.py": "from pkg import b\n",  # a -> b -> a at module level
            "pkg/b.py": "import pkg.a\n",
            "pkg/c.py": "def f():\n    from pkg.d import x\n",  # c -> d lazily, d -> c at the top
            "pkg/d.py": "from . import c\nx = 1\n",
            "pkg/e.py": (
                "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.f import F\n"
            ),  # annotations only: no edge
            "pkg/f.py": "from pkg.e import *\n",
        },
    )
    found = _tool().cycles(pkg)
    assert found["module_level"] == [["pkg.a", "pkg.b", "pkg.a"]]
    assert found["with_lazy"] == [["pkg.a", "pkg.b", "pkg.a"], ["pkg.c", "pkg.d", "pkg.c"]]
