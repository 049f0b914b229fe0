"""List the import cycles among vftwin's modules, read from the source (AST, nothing imported).

Two kinds, reported apart:

* **module level**: imports that run when the module is imported (at the top, or under a
  module-level `if`/`try`); a cycle of these depends on import order and breaks on a partial
  module. `tests/architecture/test_import_cycles.py` keeps them at zero.
* **with lazy imports**: module-level imports plus those inside functions and methods (run
  when called): a cycle of these is a mutual dependency at run time, not an import error.

Imports under `if TYPE_CHECKING:` (annotations only) never count. An import names the most
specific module it loads: `from vftwin.planner import reuse` is an edge to
`vftwin.planner.reuse`, `from vftwin.planner.problem import Problem` one to
`vftwin.planner.problem` (a parent package's `__init__` only when the import names it).

    python tools/import_cycles.py            # both kinds, one cycle per strongly connected set
    python tools/import_cycles.py --json
    python tools/import_cycles.py --packages  # and the packages that reach each other
"""

from __future__ import annotations

import argparse
import ast
import json
import sys
from collections.abc import Iterable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
Graph = dict[str, set[str]]


def _type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def module_names(package: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every .py file under `package` (its parent the root)."""
    out: dict[str, Path] = {}
    for f in sorted(package.rglob("*.py")):
        parts = list(f.relative_to(package.parent).with_suffix("").parts)
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def imports(
    source: str, module: str, is_package: bool = False
) -> list[tuple[str, str | None, bool]]:
    """(module, name imported from it or None, at module level) of every import outside
    `if TYPE_CHECKING:`; `import a.b` gives ("a.b", None, ...)."""
    out: list[tuple[str, str | None, bool]] = []
    pkg = module.split(".") if is_package else module.split(".")[:-1]

    def visit(node: ast.AST, top: bool) -> None:
        if isinstance(node, ast.If) and _type_checking(node.test):
            for n in node.orelse:
                visit(n, top)
            return
        if isinstance(node, ast.Import):
            out.extend((a.name, None, top) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = pkg[: len(pkg) - (node.level - 1)]
                base = ".".join([*up, base] if base else up)
            out.extend((base, a.name, top) for a in node.names)
        inner = top and not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
        for child in ast.iter_child_nodes(node):
            visit(child, inner)

    visit(ast.parse(source), True)
    return out


def graphs(package: Path = ROOT / "vftwin") -> tuple[Graph, Graph]:
    """(module-level edges, module-level and lazy edges) among the package's modules."""
    mods = module_names(package)
    top: Graph = {m: set() for m in mods}
    lazy: Graph = {m: set() for m in mods}
    for m, f in mods.items():
        for base, name, at_top in imports(
            f.read_text(encoding="utf-8"), m, f.name == "__init__.py"
        ):
            # `from P import x` with P.x a module loads P.x (P's __init__ is its parent)
            target = f"{base}.{name}" if name and f"{base}.{name}" in mods else base
            if target not in mods or target == m:
                continue
            lazy[m].add(target)
            if at_top:
                top[m].add(target)
    return top, lazy


def strongly_connected(graph: Graph) -> list[list[str]]:
    """The graph's strongly connected sets of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return sorted(out)


def shortest_cycle(graph: Graph, members: Iterable[str]) -> list[str]:
    """One shortest cycle through the first module of a strongly connected set (BFS)."""
    inside = set(members)
    start = min(inside)
    prev: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & inside):
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(prev[path[-1]])
                    return [*reversed(path), start]
                if w not in prev:
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    return [start]


def package_graph(graph: Graph, depth: int = 2) -> Graph:
    """The edges between packages (module names cut to `depth` parts: vftwin.planner)."""
    out: Graph = {}
    for a, bs in graph.items():
        pa = ".".join(a.split(".")[:depth])
        out.setdefault(pa, set())
        for b in bs:
            pb = ".".join(b.split(".")[:depth])
            out.setdefault(pb, set())
            if pa != pb:
                out[pa].add(pb)
    return out


def cycles(package: Path = ROOT / "vftwin") -> dict[str, list[list[str]]]:
    """{"module_level": [...], "with_lazy": [...]}: one shortest cycle per strongly connected
    set of modules, each as a path that ends where it starts."""
    top, lazy = graphs(package)
    return {
        kind: [shortest_cycle(g, c) for c in strongly_connected(g)]
        for kind, g in (("module_level", top), ("with_lazy", lazy))
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true", help="print the cycles as JSON")
    ap.add_argument(
        "--packages",
        action="store_true",
        help="also the strongly connected sets of packages (vftwin.X), lazy "
        "imports counted: layers that reach each other",
    )
    args = ap.parse_args(argv)
    found = cycles()
    if args.packages:
        g = package_graph(graphs()[1])
        found["packages"] = [sorted(c) for c in strongly_connected(g)]
    if args.json:
        print(json.dumps(found, indent=1))
        return 0
    for kind, title in (
        ("module_level", "module-level import cycles"),
        ("with_lazy", "cycles with imports inside functions"),
        ("packages", "packages that reach each other"),
    ):
        if kind not in found:
            continue
        print(f"{title}: {len(found[kind])}")
        for c in found[kind]:
            print("  " + (" -> " if kind != "packages" else ", ").join(c))
    return 0


if __name__ == "__main__":
    sys.exit(main())
