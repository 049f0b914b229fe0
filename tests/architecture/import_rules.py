"""The import rules of docs/architecture.md, checked on the source (AST, nothing imported).

A rule forbids a layer (a package or module under the tree, or a plugin folder) to import
some modules. Every import counts, also one inside a function (a lazy import is still a
dependency), except those under `if TYPE_CHECKING:` (annotations only).
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

OTHER_LAYERS = ("vftwin.authoring", "vftwin.campaign", "vftwin.cli", "vftwin.view")
# the built-in plugins' two halves (docs/architecture.md, "Two-half plugins"): every module of
# vftwin/plugins_builtin is in one of them (a test checks)
_BUILTIN = "vftwin.plugins_builtin."
PLANNER_HALVES = tuple(_BUILTIN + m for m in (
    "slides", "rotations", "moves", "pivot", "constraints", "constraint_base", "physics",
    "heuristics", "strategies", "risk", "reasons", "_common", "palm"))
TWIN_HALVES = (_BUILTIN + "executors", _BUILTIN + "twin_executors", _BUILTIN + "palm_executor")
# layer (a path under the repository) -> module prefixes it must not import
RULES: dict[str, tuple[str, ...]] = {
    "vftwin/errors.py": ("vftwin.model", "vftwin.planner", "vftwin.twin", *OTHER_LAYERS),
    "vftwin/storage.py": ("vftwin.model", "vftwin.planner", "vftwin.twin", *OTHER_LAYERS),
    "vftwin/palette.py": ("vftwin.model", "vftwin.planner", "vftwin.twin", *OTHER_LAYERS),
    "vftwin/schemas": ("pybullet", "vftwin.model", "vftwin.planner", "vftwin.twin",
                       *OTHER_LAYERS),
    "vftwin/model": ("pybullet", "open3d", "vftwin.planner", "vftwin.twin",
                     "vftwin.plugins_builtin", *OTHER_LAYERS),
    "vftwin/planner": ("pybullet", "open3d", "vftwin.twin", *OTHER_LAYERS),
    "vftwin/twin": ("open3d", "vftwin.planner", *PLANNER_HALVES, *OTHER_LAYERS),
    # the twin halves: the executors' registration (light: no PyBullet, not even the twin, it
    # names its functions by path) and the executors themselves
    "vftwin/plugins_builtin/executors.py": ("pybullet", "vftwin.planner", "vftwin.twin",
                                            *PLANNER_HALVES, *OTHER_LAYERS),
    "vftwin/plugins_builtin/twin_executors.py": ("vftwin.planner", *PLANNER_HALVES,
                                                 *OTHER_LAYERS),
    "vftwin/plugins_builtin/palm_executor.py": ("vftwin.planner", *PLANNER_HALVES,
                                                *OTHER_LAYERS),
    "plugins/vftwin-regrasp/vftwin_regrasp/executors.py": (
        "pybullet", "vftwin.planner", "vftwin.twin", "vftwin_regrasp.planner",
        "vftwin_regrasp.model"),
    "vftwin/authoring": ("pybullet", "vftwin.twin", "vftwin.campaign", "vftwin.cli",
                         "vftwin.view"),
    "vftwin/campaign": ("vftwin.cli", "vftwin.view"),
    # the closed loop (a controller over the planner, run in the twin and in campaigns) and the
    # feasibility atlas (model verdicts against twin runs): above the planner and the twin
    "vftwin/control": ("open3d", "vftwin.authoring", "vftwin.cli", "vftwin.view",
                       "vftwin.atlas", "vftwin.design", "vftwin.robot"),
    "vftwin/atlas": ("open3d", "vftwin.authoring", "vftwin.cli", "vftwin.view",
                     "vftwin.control", "vftwin.design", "vftwin.robot"),
    "vftwin/robot": ("vftwin.cli", "vftwin.view", "vftwin.authoring"),
    "vftwin/view": ("pybullet", "vftwin.cli"),
    "vftwin/design": ("pybullet", "vftwin.cli"),
    "vftwin/plugins_builtin": ("vftwin.cli", "vftwin.campaign", "vftwin.view"),
    "plugins": ("vftwin.cli",),
}
# file -> module prefixes it may import although its layer must not, with the reason
EXCEPTIONS: dict[str, tuple[str, ...]] = {
    # the planner benchmark's random objects are authored objects (issue 14's benchmark code,
    # not on the planning path; it imports authoring lazily, inside its builders)
    "vftwin/planner/bench_objects.py": ("vftwin.authoring",),
}


@dataclass(frozen=True)
class Violation:
    path: str
    line: int
    module: str
    rule: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: imports {self.module} ({self.rule} must not)"


def _module_of(root: Path, path: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imports(source: str, module: str = "") -> list[tuple[int, str]]:
    """(line, absolute module) of every import outside `if TYPE_CHECKING:` blocks."""
    out: list[tuple[int, str]] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for n in node.orelse:
                visit(n)
            return
        if isinstance(node, ast.Import):
            out.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from the importing module's package
                pkg = module.split(".")[: len(module.split(".")) - node.level]
                base = ".".join([*pkg, base] if base else pkg)
            out.append((node.lineno, base))
            out.extend((node.lineno, f"{base}.{a.name}") for a in node.names)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(ast.parse(source))
    return out


def violations(root: Path, rules: dict[str, tuple[str, ...]] = RULES,
               exceptions: dict[str, tuple[str, ...]] = EXCEPTIONS) -> list[Violation]:
    found: set[Violation] = set()
    for layer, banned in rules.items():
        base = root / layer
        files = [base] if base.suffix == ".py" else sorted(base.rglob("*.py"))
        for f in files:
            rel = f.relative_to(root).as_posix()
            for line, mod in imports(f.read_text(encoding="utf-8"), _module_of(root, f)):
                for b in banned:
                    if b in exceptions.get(rel, ()):
                        continue
                    if mod == b or mod.startswith(b + "."):
                        found.add(Violation(rel, line, b, layer))
    return sorted(found, key=lambda v: (v.path, v.line, v.module))
