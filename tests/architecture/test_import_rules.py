"""The layers' import rules (docs/architecture.md) hold on the tree, and the checker catches
each kind of break on a synthetic tree."""

from __future__ import annotations

from pathlib import Path

from tests.architecture.import_rules import PLANNER_HALVES, RULES, TWIN_HALVES, violations
from vftwin.plugins import BUILTIN_PLUGINS, BUILTIN_TWIN_PLUGINS

ROOT = Path(__file__).resolve().parents[2]


def test_the_tree_keeps_the_import_rules() -> None:
    found = violations(ROOT)
    assert not found, "import rules of docs/architecture.md broken:\n" + "\n".join(map(str, found))


def test_every_rule_names_a_layer_that_exists() -> None:
    assert all((ROOT / layer).exists() for layer in RULES)


def test_every_builtin_plugin_module_is_in_one_half() -> None:
    """A new module under vftwin/plugins_builtin must be put in a half (and so under the
    twin's rules); the registered halves are the ones the rules name."""
    mods = {f"vftwin.plugins_builtin.{p.stem}"
            for p in (ROOT / "vftwin" / "plugins_builtin").glob("*.py") if p.stem != "__init__"}
    assert mods == set(PLANNER_HALVES) | set(TWIN_HALVES)
    assert not set(PLANNER_HALVES) & set(TWIN_HALVES)
    assert set(BUILTIN_PLUGINS) <= set(PLANNER_HALVES)
    assert set(BUILTIN_TWIN_PLUGINS) <= set(TWIN_HALVES)


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp_path


def test_the_checker_finds_each_kind_of_break(tmp_path: Path) -> None:
    root = _tree(tmp_path, {
        "vftwin/model/geometry.py": "import numpy\nimport pybullet as pb\n",
        "vftwin/twin/trial.py": "def f():\n    from vftwin.planner.api import plan\n",
        "vftwin/twin/sub/deep.py": "from ...planner import search\n",
        "plugins/x/x/__init__.py": "from vftwin.cli.app import app\nfrom vftwin.twin import arms\n",
    })
    rules = {"vftwin/model": RULES["vftwin/model"], "vftwin/twin": RULES["vftwin/twin"],
             "plugins": RULES["plugins"]}
    got = {(v.path, v.line, v.module) for v in violations(root, rules)}
    assert got == {("vftwin/model/geometry.py", 2, "pybullet"),
                   ("vftwin/twin/trial.py", 2, "vftwin.planner"),
                   ("vftwin/twin/sub/deep.py", 1, "vftwin.planner"),
                   ("plugins/x/x/__init__.py", 1, "vftwin.cli")}


def test_annotation_only_imports_are_allowed(tmp_path: Path) -> None:
    root = _tree(tmp_path, {"vftwin/twin/world.py": (
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
        "    from vftwin.planner.problem import Problem\nelse:\n    import vftwin.cli\n")})
    got = [(v.line, v.module) for v in violations(root, {"vftwin/twin": RULES["vftwin/twin"]})]
    assert got == [(5, "vftwin.cli")]
