"""Issue 34: a measured state names its object (and the object's version: its digest,
vftwin/model/identity.py); `vftwin next` refuses one measured on another object or on
another version of the plan's object, and takes one without them (older drivers)."""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from vftwin.model.catalog import Catalog
from vftwin.model.identity import object_digest

from .test_controller import measured_from
from .test_next_inputs import FAST, TASK, dumps, run_next

Cli = Callable[..., tuple[int, str, str]]


def test_next_checks_the_measured_object(cli: Cli, monkeypatch: pytest.MonkeyPatch,
                                         tmp_path: Path, plan_doc: dict[str, Any]) -> None:
    m0 = measured_from(plan_doc, plan_doc["start"])
    digest = object_digest(Catalog().load("square_prism").spec)
    for extra in ({}, {"object": "square_prism"},
                  {"object": "square_prism", "object_digest": digest}):
        code, _, err, _ = run_next(cli, monkeypatch, [TASK, "--state", "-", *FAST],
                                   dumps({**copy.deepcopy(m0), **extra}))
        assert code == 0, (extra, err)
    code, out, err, _ = run_next(cli, monkeypatch, [TASK, "--state", "-", *FAST],
                                 dumps({**m0, "object": "hexagonal_prism_tall"}))
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert "measured on 'hexagonal_prism_tall', the plan is for 'square_prism'" in err
    other = "0123456789abcdef"
    code, out, err, _ = run_next(cli, monkeypatch, [TASK, "--state", "-", *FAST],
                                 dumps({**m0, "object_digest": other}))
    assert code == 2 and "another version of 'square_prism'" in err and digest in err, err
    code, _, err, _ = run_next(cli, monkeypatch, [TASK, "--state", "-", *FAST],
                               dumps({**m0, "object_digest": "XYZ"}))
    assert code == 2 and "object_digest" in err, err

