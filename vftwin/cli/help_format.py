"""Help in click's plain words: `--trials INTEGER`, `TASK_ID`, not `<int range>`, `{name}`.

Command lists show each command's whole first paragraph. The pinned typer labels every
value with its Python type (`<list[Path]>`, `<int range>`), and arguments as `{name}` or
`[name]` in lower case. Options without an explicit metavar get click's classic names
here; arguments are shown in upper case, like click does.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, get_args, get_origin

CLICK_NAMES = {int: "INTEGER", float: "FLOAT", str: "TEXT", Path: "PATH", bool: "BOOLEAN"}
# typer 0.28 keeps the click type, not the annotation: its name gives the label (a range's
# bounds are in the help text: "at least 1")
TYPE_NAMES = {"int": "INTEGER", "integer": "INTEGER", "float": "FLOAT", "str": "TEXT",
              "text": "TEXT", "path": "PATH", "boolean": "BOOLEAN", "integer range": "INTEGER",
              "float range": "FLOAT"}


def _element(annotation: Any) -> Any:
    """`list[Path] | None` -> Path; `int | None` -> int."""
    while True:
        args = [a for a in get_args(annotation) if a is not type(None)]
        if get_origin(annotation) is list or (args and get_origin(annotation) is not tuple
                                              and len(args) == 1):
            annotation = args[0]
            continue
        return annotation


def _plain_option(p: Any) -> None:
    if p.metavar is not None or getattr(p, "is_flag", False) or getattr(p, "count", False):
        return
    desc = getattr(p, "type_descriptor", None)
    if desc is not None:  # typer 0.29: the annotation
        name = CLICK_NAMES.get(_element(getattr(desc, "annotation", None)))
    else:
        name = TYPE_NAMES.get(str(getattr(getattr(p, "type", None), "name", "")))
    if name is not None:
        p.metavar = name


def _plain_argument(p: Any) -> None:
    label = (p.metavar or p.name).upper()
    shown = label + ("..." if p.nargs != 1 else "")
    p.metavar = shown
    p.display_type_rich = lambda ctx: None  # the type is in the help text already
    usage = shown if p.required else f"[{shown}]"
    p.get_usage_pieces = lambda ctx: [usage]  # not typer's {name} (0.28) or [name]


def plain_help(cmd: Any) -> Any:
    """Rewrite the help labels of `cmd` and every subcommand in place; returns `cmd`."""
    for p in getattr(cmd, "params", []):
        if type(p).__name__ == "TyperArgument":
            _plain_argument(p)
        elif type(p).__name__ == "TyperOption":
            _plain_option(p)
    if not getattr(cmd, "short_help", None) and getattr(cmd, "help", None):
        # The whole first paragraph in command lists, not cut at 45 characters with "...".
        cmd.short_help = " ".join(cmd.help.strip().split("\n\n")[0].split())
    for sub in (getattr(cmd, "commands", None) or {}).values():
        plain_help(sub)
    return cmd
