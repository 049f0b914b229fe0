"""Shared test helpers: run the CLI in-process and capture its output."""

from __future__ import annotations

import json
from typing import Any


def run_cli(capsys, args: list[str]) -> tuple[int, str, str]:
    from vftwin.cli.main import main

    capsys.readouterr()
    rc = main(args)
    out = capsys.readouterr()
    return rc, out.out, out.err


def run_json(capsys, args: list[str]) -> tuple[int, dict[str, Any]]:
    rc, out, err = run_cli(capsys, args + ["--json"])
    return rc, json.loads(out)


def one_error(capsys, args: list[str], code: int = 2) -> str:
    """The one `error:` line the CLI prints for `args`, after exiting with `code`."""
    rc, out, err = run_cli(capsys, args)
    assert rc == code, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]
