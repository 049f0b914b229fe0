"""The one plugin manager and the registry built from it.

Built-in plugins are a plain tuple of module names, registered next to the external ones
found in the entry-point group `vftwin`. `VFTWIN_PLUGINS` controls external plugins:
unset or `all` loads every installed one, `none` (or `0`) blocks them all, and a
comma-separated list of entry-point names loads only those. Tests set it to `none`.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import metadata
from typing import Any

import pluggy

from vftwin import hookspecs
from vftwin.errors import NotFoundError, PluginError

ENV_PLUGINS = "VFTWIN_PLUGINS"
BUILTIN_PLUGINS: tuple[str, ...] = (
    "vftwin.plugins_builtin.slides",
    "vftwin.plugins_builtin.rotations",
    "vftwin.plugins_builtin.moves",
    "vftwin.plugins_builtin.pivot",
    "vftwin.plugins_builtin.constraints",
    "vftwin.plugins_builtin.physics",
    "vftwin.plugins_builtin.heuristics",
    "vftwin.plugins_builtin.strategies",
    "vftwin.plugins_builtin.risk",
    "vftwin.plugins_builtin.palm",
    "vftwin.plugins_builtin.palm_executor",
)
KINDS = ("primitive", "executor", "constraint", "heuristic", "strategy", "step_cost")


@dataclass(frozen=True)
class Entry:
    kind: str
    name: str
    obj: Any
    source: str  # "builtin" or "<distribution> <version> (<entry point>)"
    module: str


@dataclass
class Registry:
    entries: dict[str, dict[str, Entry]] = field(default_factory=lambda: {k: {} for k in KINDS})

    def add(self, kind: str, obj: Any, source: str, module: str) -> None:
        name = getattr(obj, "name", None)
        if not isinstance(name, str) or not name:
            raise PluginError(f"{source}: registered a {kind} without a name")
        if name in self.entries[kind]:
            other = self.entries[kind][name].source
            raise PluginError(f"{source}: {kind} {name!r} is already registered by {other}")
        self.entries[kind][name] = Entry(kind, name, obj, source, module)

    def get(self, kind: str, name: str) -> Any:
        try:
            return self.entries[kind][name].obj
        except KeyError:
            known = ", ".join(sorted(self.entries[kind])) or "none"
            raise NotFoundError(f"no {kind} named {name!r} (known: {known})") from None

    def names(self, kind: str) -> list[str]:
        return list(self.entries[kind])

    def all(self, kind: str) -> list[Any]:
        return [e.obj for e in self.entries[kind].values()]

    def source(self, kind: str, name: str) -> str:
        return self.entries[kind][name].source

    def executor_for(self, primitive: str) -> Any | None:
        e = self.entries["executor"].get(primitive)
        return e.obj if e is not None else None


def _allowed_external() -> set[str] | None:
    """None = all, empty set = none."""
    v = os.environ.get(ENV_PLUGINS, "all").strip()
    if v.lower() in ("", "all", "1"):
        return None
    if v.lower() in ("none", "0"):
        return set()
    return {p.strip() for p in v.split(",") if p.strip()}


def make_manager() -> tuple[pluggy.PluginManager, dict[str, str]]:
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    sources: dict[str, str] = {}
    for modname in BUILTIN_PLUGINS:
        mod = importlib.import_module(modname)
        pm.register(mod, name=modname)
        sources[modname] = "builtin"
    allowed = _allowed_external()
    if allowed != set():
        for ep in metadata.entry_points(group=hookspecs.PROJECT):
            if allowed is not None and ep.name not in allowed:
                continue
            dist = getattr(ep, "dist", None)
            where = f"{dist.name} {dist.version}" if dist else "unknown distribution"
            try:
                mod = ep.load()
            except Exception as e:  # a broken plugin must not take the host down silently
                raise PluginError(
                    f"plugin {ep.name!r} ({where}) failed to load: {type(e).__name__}: {e}; "
                    f"set {ENV_PLUGINS}=none to run without external plugins"
                ) from e
            pm.register(mod, name=ep.name)
            sources[ep.name] = f"{where} (entry point {ep.name})"
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as e:
        raise PluginError(f"a plugin implements an unknown hook: {e}") from e
    return pm, sources


@lru_cache(maxsize=4)
def _registry_for(env_value: str) -> Registry:
    pm, sources = make_manager()
    reg = Registry()
    hooks = {
        "primitive": "vftwin_register_primitives",
        "executor": "vftwin_register_executors",
        "constraint": "vftwin_register_constraints",
        "heuristic": "vftwin_register_heuristics",
        "strategy": "vftwin_register_strategies",
        "step_cost": "vftwin_register_step_costs",
    }
    for kind, hook in hooks.items():
        caller = getattr(pm.hook, hook)
        for impl in caller.get_hookimpls():
            plugin_name = impl.plugin_name
            source = sources.get(plugin_name, plugin_name)
            module = getattr(impl.plugin, "__name__", plugin_name)

            def register(obj: Any, _k: str = kind, _s: str = source, _m: str = module) -> None:
                reg.add(_k, obj, _s, _m)

            try:
                impl.function(register=register)
            except PluginError:
                raise
            except Exception as e:
                raise PluginError(
                    f"plugin {plugin_name!r} ({source}) raised in {hook}: {e}"
                ) from e
    return reg


def plan_stats(primitives: Sequence[Any], constraints: Sequence[str], heuristic: str,
               used: Iterable[str]) -> dict[str, Any]:
    """What a plan's `stats` says about its plugins: whether the heuristic's admissibility
    holds with these primitives and constraints (and if not, why), and where each primitive
    the plan uses comes from when it is not built in (so the twin can name the plugin)."""
    from vftwin.plugin_types import unmet_assumptions

    reg = registry()
    h = reg.get("heuristic", heuristic)
    unmet = unmet_assumptions(h, primitives, constraints)
    sources = {n: reg.source("primitive", n) for n in dict.fromkeys(used)
               if n in reg.entries["primitive"] and reg.source("primitive", n) != "builtin"}
    return {
        "heuristic_admissible": bool(getattr(h, "admissible", False)) and not unmet,
        "heuristic_assumptions_unmet": unmet,
        "primitive_sources": sources,
    }


def missing_executors(plan: dict[str, Any]) -> list[tuple[str, str]]:
    """(primitive, where it comes from) for every primitive of the plan that no installed
    plugin gives the twin an executor for. Imports no PyBullet."""
    reg = registry()
    sources = (plan.get("stats") or {}).get("primitive_sources") or {}
    out: dict[str, str] = {}
    for step in plan.get("steps", []):
        prim = str(step.get("primitive"))
        if reg.executor_for(prim) is None and prim not in out:
            where = sources.get(prim) or (reg.source("primitive", prim)
                                          if prim in reg.entries["primitive"] else None)
            out[prim] = where or "a plugin that is not installed here"
    return list(out.items())


def check_executors(plan: dict[str, Any]) -> None:
    """PluginError naming the first primitive without a twin executor and its plugin."""
    missing = missing_executors(plan)
    if missing:
        prim, where = missing[0]
        more = f" (and {len(missing) - 1} more: " + ", ".join(m for m, _ in missing[1:]) + ")" \
            if len(missing) > 1 else ""
        raise PluginError(f"the twin has no executor for primitive {prim!r}{more}; install "
                          f"the plugin that provides it ({where}) and check `vftwin plugins "
                          f"list`")


def registry() -> Registry:
    return _registry_for(os.environ.get(ENV_PLUGINS, "all"))


def reset_registry() -> None:
    _registry_for.cache_clear()
