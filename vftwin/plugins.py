"""The plugin managers and the registries built from them.

A plugin comes in two halves. The planner half registers primitives, constraints, heuristics,
strategies and step costs; the twin half registers executors. Built-in halves are plain
tuples of module names (`BUILTIN_PLUGINS`, `BUILTIN_TWIN_PLUGINS`), external ones entry
points: the planner half (or a whole one-module plugin) in group `vftwin`, the twin half in
group `vftwin.twin`.

* `registry()`: both halves of every plugin (planning, `vftwin plugins list`).
* `twin_registry()`: executors only, from the twin halves: the built-in one, every
  `vftwin.twin` entry point, and the `vftwin` module of a distribution that declares no
  `vftwin.twin` entry point (a one-module plugin, as before: only its executor hook is
  called). A twin trial loads no planner half, so never the planner.

`VFTWIN_PLUGINS` controls external plugins: unset or `all` loads every installed one, `none`
(or `0`) blocks them all, and a comma-separated list of entry-point names loads only those
(in both groups). Tests set it to `none`.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import pluggy

from vftwin import hookspecs
from vftwin.errors import NotFoundError, PluginError

if TYPE_CHECKING:
    from vftwin.plugin_discovery import FoundEntryPoint
    from vftwin.schemas.plan import PlanFile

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
)
# the twin halves: executors registered by "module:function" path (no PyBullet until used)
BUILTIN_TWIN_PLUGINS: tuple[str, ...] = ("vftwin.plugins_builtin.executors",
                                         "vftwin.plugins_builtin.palm_executor")
TWIN_GROUP = f"{hookspecs.PROJECT}.twin"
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


def _installed() -> list[FoundEntryPoint] | None:
    """Every installed entry point of both groups, read once (vftwin/plugin_discovery.py),
    or None when VFTWIN_PLUGINS blocks them all (then no metadata file is even read)."""
    if _allowed_external() == set():
        return None
    from vftwin.plugin_discovery import entry_points

    return entry_points((hookspecs.PROJECT, TWIN_GROUP))


def _external(group: str, installed: list[FoundEntryPoint] | None) -> list[FoundEntryPoint]:
    allowed = _allowed_external()
    if installed is None or allowed == set():
        return []
    return [ep for ep in installed
            if ep.group == group and (allowed is None or ep.name in allowed)]


def _load(ep: FoundEntryPoint, where: str) -> Any:
    try:
        return ep.load()
    except Exception as e:  # a broken plugin must not take the host down silently
        raise PluginError(
            f"plugin {ep.name!r} ({where}) failed to load: {type(e).__name__}: {e}; "
            f"set {ENV_PLUGINS}=none to run without external plugins"
        ) from e


def make_manager(twin_only: bool = False) -> tuple[pluggy.PluginManager, dict[str, str]]:
    """The plugin manager of both halves, or (`twin_only`) of the twin halves alone."""
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    sources: dict[str, str] = {}
    builtin = BUILTIN_TWIN_PLUGINS if twin_only else (*BUILTIN_PLUGINS, *BUILTIN_TWIN_PLUGINS)
    for modname in builtin:
        pm.register(importlib.import_module(modname), name=modname)
        sources[modname] = "builtin"
    installed = _installed()
    twin_eps = _external(TWIN_GROUP, installed)
    with_twin_half = {ep.dist_name for ep in twin_eps if ep.dist_name is not None}
    main_eps = [ep for ep in _external(hookspecs.PROJECT, installed)
                if not twin_only or ep.dist_name not in with_twin_half]
    for group, eps in ((hookspecs.PROJECT, main_eps), (TWIN_GROUP, twin_eps)):
        for ep in eps:
            where = (f"{ep.dist_name} {ep.dist_version}" if ep.dist_name
                     else "unknown distribution")
            mod = _load(ep, where)
            if pm.is_registered(mod):  # both groups name one module
                continue
            name = ep.name if group == hookspecs.PROJECT else f"{ep.name} ({group})"
            pm.register(mod, name=name)
            sources[name] = f"{where} (entry point {ep.name})"
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as e:
        raise PluginError(f"a plugin implements an unknown hook: {e}") from e
    return pm, sources


HOOKS = {
    "primitive": "vftwin_register_primitives",
    "executor": "vftwin_register_executors",
    "constraint": "vftwin_register_constraints",
    "heuristic": "vftwin_register_heuristics",
    "strategy": "vftwin_register_strategies",
    "step_cost": "vftwin_register_step_costs",
}


@lru_cache(maxsize=8)
def _registry_for(env_value: str, twin_only: bool = False) -> Registry:
    pm, sources = make_manager(twin_only)
    reg = Registry()
    for kind, hook in HOOKS.items():
        if twin_only and kind != "executor":
            continue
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


def missing_executors(primitives: Iterable[str], sources: Mapping[str, Any] | None = None
                      ) -> list[tuple[str, str]]:
    """(primitive, where it comes from) for every one of `primitives` that no installed
    plugin gives the twin an executor for; `sources`: a plan's `stats.primitive_sources`
    (where the planner found them). Imports no PyBullet, and no planner half unless one is
    missing and the plan does not say where its primitive comes from."""
    twin = twin_registry()
    sources = sources or {}
    out: dict[str, str] = {}
    for prim in primitives:
        if twin.executor_for(prim) is None and prim not in out:
            where = sources.get(prim)
            if where is None:
                reg = registry()
                where = reg.source("primitive", prim) if prim in reg.entries["primitive"] else None
            out[prim] = where or "a plugin that is not installed here"
    return list(out.items())


def check_executors(plan: PlanFile) -> None:
    """PluginError naming the first primitive of the plan without a twin executor and its
    plugin."""
    sources = plan.stats.get("primitive_sources")
    check_primitives([s.primitive for s in plan.steps],
                     sources if isinstance(sources, dict) else None)


def check_primitives(primitives: Sequence[str], sources: Mapping[str, Any] | None = None
                     ) -> None:
    """PluginError naming the first of `primitives` without a twin executor and its
    plugin (`sources`: as for `missing_executors`)."""
    missing = missing_executors(primitives, sources)
    if missing:
        prim, where = missing[0]
        more = f" (and {len(missing) - 1} more: " + ", ".join(m for m, _ in missing[1:]) + ")" \
            if len(missing) > 1 else ""
        raise PluginError(f"the twin has no executor for primitive {prim!r}{more}; install "
                          f"the plugin that provides it ({where}) and check `vftwin plugins "
                          f"list`")


def registry() -> Registry:
    """Both halves of every plugin."""
    return _registry_for(os.environ.get(ENV_PLUGINS, "all"))


def twin_registry() -> Registry:
    """The executors alone, from the plugins' twin halves (no planner half is imported)."""
    return _registry_for(os.environ.get(ENV_PLUGINS, "all"), True)


def reset_registry() -> None:
    _registry_for.cache_clear()
