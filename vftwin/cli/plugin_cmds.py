"""`plugins list`, `plugins new`, `plugins install`, `plugins uninstall`."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from vftwin.cli.app import JsonOpt, emit_json, plugins_app, stderr, stdout
from vftwin.errors import InputError, PluginError
from vftwin.plugin_scaffold import SCAFFOLD_KINDS, scaffold
from vftwin.plugin_types import unmet_assumptions
from vftwin.plugins import KINDS, Registry, registry

NOTE_KEYS = ("family", "executor", "default_enabled", "admissible", "assumptions_unmet")


def _row(reg: Registry, kind: str, e: Any, enabled: list[str]) -> dict[str, Any]:
    o = e.obj
    row: dict[str, Any] = {
        "kind": kind,
        "name": e.name,
        "source": e.source,
        "module": e.module,
        "description": getattr(o, "description", ""),
    }
    if kind == "primitive":
        row["family"] = getattr(o, "family", "")
        row["reference_cost"] = getattr(o, "reference_cost", None)
        ex = reg.entries["executor"].get(e.name)
        row["executor"] = ex is not None
        row["executor_source"] = ex.source if ex is not None else None
        row["executor_module"] = ex.module if ex is not None else None
    if kind == "executor":
        row["primitive_registered"] = e.name in reg.entries["primitive"]
    if kind == "constraint":
        row["default_enabled"] = bool(getattr(o, "default_enabled", False))
    if kind == "heuristic":
        unmet = unmet_assumptions(o, reg.all("primitive"), enabled)
        row["admissible"] = bool(getattr(o, "admissible", False)) and not unmet
        row["claims_admissible"] = bool(getattr(o, "admissible", False))
        row["assumptions_unmet"] = unmet
    return row


@plugins_app.command("list")
def plugins_list(as_json: JsonOpt = False) -> None:
    """List every primitive (with its twin executor), executor, constraint, heuristic and
    strategy with where it comes from. A heuristic is admissible only if the assumptions its
    claim rests on hold with the installed primitives and default constraints."""
    reg = registry()
    enabled = [c.name for c in reg.all("constraint") if getattr(c, "default_enabled", False)]
    rows = [_row(reg, kind, e, enabled) for kind in KINDS for e in reg.entries[kind].values()]
    if as_json:
        emit_json({"plugins": rows})
        return
    t = Table(title="plugins (VFTWIN_PLUGINS=none hides external ones)")
    for c in ("kind", "name", "source", "module", "notes"):
        t.add_column(c)
    for r in rows:
        notes = []
        for k in NOTE_KEYS:
            if k not in r:
                continue
            if k == "executor":
                # the same plugin: its twin half's module (or its own, one-module plugin)
                where = (r["executor_module"] if r["executor_source"] == r["source"]
                         else r["executor_source"])
                notes.append(f"twin executor: yes ({where})" if r[k] else "twin executor: NONE")
            elif k == "assumptions_unmet":
                notes.extend(f"NOT admissible here: {why}" for why in r[k])
            else:
                notes.append(f"{k}={r[k]}")
        t.add_row(r["kind"], r["name"], r["source"], r["module"], "; ".join(notes))
    stdout.print(t)


@plugins_app.command("new")
def plugins_new(
    name: Annotated[str, typer.Argument(help="Plugin name: lowercase letters, digits, _.")],
    kind: Annotated[
        str, typer.Option("--kind", help="primitive | heuristic | constraint | strategy")
    ] = "primitive",
    parent: Annotated[
        Path, typer.Option("--dir", help="Folder to create the distribution vftwin-NAME in.")
    ] = Path("."),
    as_json: JsonOpt = False,
) -> None:
    """Write a working plugin distribution: pyproject.toml (entry point), a module with the
    hooks and FILL IN comments, a README, and a test that plans (and, for a primitive,
    simulates) with it. Install it with `vftwin plugins install DIR`."""
    if kind not in SCAFFOLD_KINDS:
        raise InputError(f"--kind must be one of {', '.join(SCAFFOLD_KINDS)}, not {kind!r}")
    if parent.exists() and not parent.is_dir():
        raise InputError(f"--dir {parent} is a file: give the folder to create vftwin-{name} in")
    root = scaffold(name, kind, parent)
    files = sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())
    if as_json:
        emit_json({"name": name, "kind": kind, "path": str(root), "files": files})
        return
    stdout.print(f"wrote {root}: {', '.join(files)}", markup=False)
    stdout.print(f"next: vftwin plugins install {root}", markup=False)


def _pip_install(path: Path) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--editable",
           str(path)]
    if _can_build_here():
        cmd.insert(-2, "--no-build-isolation")  # build with this environment's setuptools
    return subprocess.run(cmd, capture_output=True, text=True)


def _can_build_here() -> bool:
    """Can this environment's setuptools build a wheel without build isolation? It needs
    `bdist_wheel`: the `wheel` package, or setuptools >= 70.1 (which has it built in). A plain
    venv's setuptools 65 has neither: then pip builds in an isolated environment."""
    if importlib.util.find_spec("setuptools") is None:
        return False
    if importlib.util.find_spec("wheel") is not None:
        return True
    from importlib.metadata import PackageNotFoundError, version

    try:
        major, minor = (int(x) for x in version("setuptools").split(".")[:2])
    except (PackageNotFoundError, ValueError):
        return False
    return (major, minor) >= (70, 1)


def _registered_by(dist_name: str) -> list[dict[str, Any]]:
    """What the installed distribution registers, seen by a fresh process (as the next
    `vftwin` command will see it)."""
    code = ("import json; from vftwin.plugins import KINDS, registry; r = registry(); "
            "print(json.dumps([{'kind': k, 'name': e.name, 'source': e.source} "
            "for k in KINDS for e in r.entries[k].values() if e.source != 'builtin']))")
    env = {k: v for k, v in __import__("os").environ.items() if k != "VFTWIN_PLUGINS"}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or ["no output"])[-1]
        raise PluginError(f"installed {dist_name}, but vftwin cannot load it: {last}")
    import json

    rows = json.loads(r.stdout.strip().splitlines()[-1])
    norm = dist_name.lower().replace("_", "-")
    return [x for x in rows if x["source"].lower().replace("_", "-").startswith(norm + " ")]


def _dist_name(path: Path) -> str:
    import re

    try:
        text = (path / "pyproject.toml").read_text()
    except OSError as e:
        raise InputError(f"not a plugin distribution (no pyproject.toml): {e}", str(path)) from None
    project = re.search(r"^\[project\]\s*$(.*?)(?=^\[|\Z)", text, re.M | re.S)
    name = re.search(r'^name\s*=\s*"([^"]+)"', project.group(1), re.M) if project else None
    if name is None:
        raise InputError("pyproject.toml has no [project] name", str(path))
    return name.group(1)


@plugins_app.command("install")
def plugins_install(
    path: Annotated[Path, typer.Argument(help="Folder of the plugin distribution.")],
    as_json: JsonOpt = False,
) -> None:
    """Install a plugin distribution into vftwin's own environment (editable: edits to its
    module take effect at once) and show what it registers."""
    path = path.resolve()
    if not path.is_dir():
        raise InputError("no such folder", str(path))
    dist = _dist_name(path)
    if not as_json:
        stderr.print(f"installing {dist} from {path} into {sys.prefix} ...", markup=False)
    r = _pip_install(path)
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or ["pip failed"])[-1]
        raise PluginError(f"pip could not install {dist}: {last}", str(path))
    rows = _registered_by(dist)
    if as_json:
        emit_json({"installed": dist, "path": str(path), "environment": sys.prefix,
                   "registered": rows})
        return
    stdout.print(f"installed {dist} (editable) into {sys.prefix}", markup=False)
    for x in rows:
        stdout.print(f"  {x['kind']} {x['name']}", markup=False)
    if not rows:
        stdout.print("  (it registers nothing: check its [project.entry-points.vftwin])",
                     markup=False)


def find_plugin_dist(name: str) -> tuple[str, list[str]]:
    """The installed distribution NAME names (its own name, or vftwin-NAME, or the one
    registering a plugin NAME) and the entry points it registers under `vftwin`."""
    from importlib.metadata import distributions

    def norm(x: str) -> str:
        return x.lower().replace("_", "-")

    found: list[tuple[str, list[str]]] = []
    for d in distributions():
        dist = d.metadata["Name"] or ""
        eps = [ep.name for ep in d.entry_points if ep.group == "vftwin"]
        if not eps:
            continue
        if norm(name) in (norm(dist), norm("vftwin-" + name)) or name in eps:
            found.append((dist, eps))
    if norm(name) == "vftwin":
        raise InputError("vftwin itself is no plugin: uninstall it with pip")
    if not found:
        raise InputError(f"no installed plugin distribution {name!r} (`vftwin plugins list` "
                         "names the installed plugins and their distributions)")
    if len({d for d, _ in found}) > 1:
        raise InputError(f"{name!r} names several distributions ({', '.join(d for d, _ in found)})"
                         ": give the distribution's name")
    return found[0]


@plugins_app.command("uninstall")
def plugins_uninstall(
    name: Annotated[str, typer.Argument(
        help="The plugin distribution (vftwin-NAME), or NAME, as `plugins new` made it.")],
    as_json: JsonOpt = False,
) -> None:
    """Uninstall a plugin distribution from vftwin's environment (pip uninstall); its source
    folder stays. Plans made with its primitives then no longer replay."""
    dist, eps = find_plugin_dist(name)
    r = subprocess.run([sys.executable, "-m", "pip", "uninstall", "--yes", "--quiet", dist],
                       capture_output=True, text=True)
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or ["pip failed"])[-1]
        raise PluginError(f"pip could not uninstall {dist}: {last}")
    if as_json:
        emit_json({"uninstalled": dist, "environment": sys.prefix, "entry_points": eps})
        return
    stdout.print(f"uninstalled {dist} from {sys.prefix} (it registered {', '.join(eps)})",
                 markup=False)
