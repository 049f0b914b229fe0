"""Installed plugins' entry points, read from the distributions' own metadata files.

`importlib.metadata.entry_points()` gives the same; in a `vftwin plan` process it cost about
6 % of the process's instructions (importing it, with `email`, `zipfile` and `csv`, and parsing
every installed distribution's entry points), to find usually none. This reads what the
packaging spec says a distribution installs (a `NAME-VERSION.dist-info` or `.egg-info` folder
in a folder on `sys.path`, its `entry_points.txt`, INI sections named by group:
https://packaging.python.org/en/latest/specifications/entry-points/), opens only the files that
exist, and parses only those that mention an asked group. Like importlib.metadata, a
distribution found in two folders counts once (the first on `sys.path`).

Where distributions may be found some other way (a zip file on `sys.path`, an installed finder
with its own `find_distributions`), importlib.metadata is asked instead, so nothing installed
is missed. `tests/planner/test_plugin_discovery.py` checks both give the same entry points.
"""

from __future__ import annotations

import importlib
import os
import re
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

# importlib.metadata's own pattern of an entry point's value: module, optional attribute path,
# optional extras
_VALUE = re.compile(r"(?P<module>[\w.]+)\s*(:\s*(?P<attr>[\w.]+)\s*)?((?P<extras>\[.*\])\s*)?$")
_META = (".dist-info", ".egg-info")


@dataclass(frozen=True)
class FoundEntryPoint:
    """One entry point of an installed distribution."""

    name: str
    value: str
    group: str
    dist_name: str | None = None
    dist_version: str | None = None

    def load(self) -> Any:
        """The object the entry point names (its module imported), as EntryPoint.load."""
        m = _VALUE.match(self.value)
        if m is None:
            raise ValueError(f"entry point value {self.value!r} is not module[:attribute]")
        obj = importlib.import_module(m.group("module"))
        for part in (m.group("attr") or "").split(".") if m.group("attr") else ():
            obj = getattr(obj, part)
        return obj


def entry_points(groups: Iterable[str]) -> list[FoundEntryPoint]:
    """The installed entry points of `groups`, in `sys.path` order."""
    wanted = tuple(groups)
    if _other_finders():
        return _from_importlib(wanted)
    found: list[FoundEntryPoint] = []
    seen: set[str] = set()
    for entry in sys.path:
        folder = entry or "."
        if not os.path.isdir(folder):
            if os.path.exists(folder):  # a zip file (or another kind of entry)
                return _from_importlib(wanted)
            continue
        try:
            names = sorted(os.listdir(folder))
        except OSError:
            continue
        for n in names:
            if not n.endswith(_META):
                continue
            key = _normalized(n.rsplit(".", 1)[0].split("-", 1)[0])
            if key in seen:
                continue
            seen.add(key)
            meta = os.path.join(folder, n)
            text = _read(os.path.join(meta, "entry_points.txt"))
            if text is None or not any(f"[{g}]" in text for g in wanted):
                continue
            dist_name, version = _name_version(meta, n)
            for group, name, value in _sections(text):
                if group in wanted:
                    found.append(FoundEntryPoint(name, value, group, dist_name, version))
    return found


def _other_finders() -> bool:
    """A finder on sys.meta_path that finds distributions its own way (not the path)."""
    from importlib.machinery import PathFinder

    return any(hasattr(f, "find_distributions") and f is not PathFinder for f in sys.meta_path)


def _from_importlib(groups: tuple[str, ...]) -> list[FoundEntryPoint]:
    from importlib import metadata

    eps = metadata.entry_points()
    out = []
    for g in groups:
        for ep in eps.select(group=g):
            dist = getattr(ep, "dist", None)
            out.append(
                FoundEntryPoint(
                    ep.name,
                    ep.value,
                    g,
                    dist.name if dist else None,
                    dist.version if dist else None,
                )
            )
    return out


def _normalized(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _read(path: str) -> str | None:
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except (OSError, UnicodeDecodeError):
        return None


def _name_version(meta: str, folder_name: str) -> tuple[str | None, str | None]:
    """The distribution's name and version: its metadata file's headers, else its folder's."""
    text = _read(os.path.join(meta, "METADATA")) or _read(os.path.join(meta, "PKG-INFO")) or ""
    head: dict[str, str] = {}
    for line in text.splitlines():
        if not line.strip():
            break
        k, sep, v = line.partition(":")
        if sep and k in ("Name", "Version") and k not in head:
            head[k] = v.strip()
    stem = folder_name.rsplit(".", 1)[0].split("-")
    return (
        head.get("Name") or stem[0] or None,
        head.get("Version") or (stem[1] if len(stem) > 1 else None),
    )


def _sections(text: str) -> Iterable[tuple[str, str, str]]:
    """(group, name, value) of an entry_points.txt (importlib.metadata's reading of it:
    stripped lines, "#" comments skipped, `name = value` split at the first '=')."""
    group = None
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("[") and line.endswith("]"):
            group = line[1:-1].strip()
            continue
        if group is None:
            continue
        name, sep, value = line.partition("=")
        if sep:
            yield group, name.strip(), value.strip()
