"""The root command group that builds a command only when it is run or its help is shown.

`LazyCommands` is the group's `commands` mapping: its keys are every top-level name (from the
table in vftwin/cli/main.py), a value is built on first access by a loader (which imports the
command's module and turns its typer registration into a click command). `vftwin plan` thus
builds and imports only `plan`; `vftwin --help` lists the names with their one-line help from
the table and builds nothing. With a plain dict (the whole tree, `typer.main.get_command(app)`)
`LazyRoot` is an ordinary `TyperGroup`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, MutableMapping
from typing import Any

from typer.core import TyperGroup

Loader = Callable[[str], Any]  # name -> click command, or None when nothing registers it


class LazyCommands(MutableMapping[str, Any]):
    """Top-level name -> click command, built by `load` on first access."""

    def __init__(self, names: list[str], load: Loader, short_help: Mapping[str, str]) -> None:
        self._names = list(names)
        self._load = load
        self._built: dict[str, Any] = {}
        self.short_help = dict(short_help)

    def built(self, name: str) -> Any:
        """The command if it is built already, else None (builds nothing)."""
        return self._built.get(name)

    def __getitem__(self, name: str) -> Any:
        if name not in self._built:
            if name not in self._names:
                raise KeyError(name)
            cmd = self._load(name)
            if cmd is None:
                raise KeyError(name)
            self._built[name] = cmd
        return self._built[name]

    def __setitem__(self, name: str, cmd: Any) -> None:
        if name not in self._names:
            self._names.append(name)
        self._built[name] = cmd

    def __delitem__(self, name: str) -> None:
        self._names.remove(name)
        self._built.pop(name, None)

    def __iter__(self) -> Iterator[str]:
        return iter(list(self._names))

    def __len__(self) -> int:
        return len(self._names)

    def __contains__(self, name: object) -> bool:
        return name in self._names


class LazyRoot(TyperGroup):
    """A `TyperGroup` whose command list and help need no command built when `commands` is
    a `LazyCommands`."""

    def list_commands(self, ctx: Any) -> list[str]:
        return list(self.commands)  # the names only: `.items()` would build every command

    def format_commands(self, ctx: Any, formatter: Any) -> None:
        commands = self.commands
        if not isinstance(commands, LazyCommands):
            super().format_commands(ctx, formatter)
            return
        names = list(commands)
        if not names:
            return
        limit = formatter.width - 6 - max(len(n) for n in names)
        rows = []
        for name in names:
            cmd = commands.built(name)
            text = commands.short_help.get(name) if cmd is None else None
            if text is None:
                cmd = commands.get(name)
                if cmd is None or cmd.hidden:
                    continue
                text = cmd.get_short_help_str(limit)
            rows.append((name, text))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)
