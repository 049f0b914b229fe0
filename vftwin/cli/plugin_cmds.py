"""`plugins list`."""

from __future__ import annotations

from rich.table import Table

from vftwin.cli.app import JsonOpt, emit_json, plugins_app, stdout
from vftwin.plugins import KINDS, registry


@plugins_app.command("list")
def plugins_list(as_json: JsonOpt = False) -> None:
    """List every registered primitive, constraint, heuristic and strategy with its source."""
    reg = registry()
    rows = []
    for kind in KINDS:
        for e in reg.entries[kind].values():
            o = e.obj
            extra = {}
            if kind == "primitive":
                extra["family"] = getattr(o, "family", "")
            if kind == "constraint":
                extra["default_enabled"] = bool(getattr(o, "default_enabled", False))
            if kind == "heuristic":
                extra["admissible"] = bool(getattr(o, "admissible", False))
            rows.append(
                {
                    "kind": kind,
                    "name": e.name,
                    "source": e.source,
                    "module": e.module,
                    "description": getattr(o, "description", ""),
                    **extra,
                }
            )
    if as_json:
        emit_json({"plugins": rows})
        return
    t = Table(title="plugins (VFTWIN_PLUGINS=none hides external ones)")
    for c in ("kind", "name", "source", "module", "notes"):
        t.add_column(c)
    for r in rows:
        notes = ", ".join(
            f"{k}={r[k]}" for k in ("family", "default_enabled", "admissible") if k in r
        )
        t.add_row(r["kind"], r["name"], r["source"], r["module"], notes)
    stdout.print(t)
