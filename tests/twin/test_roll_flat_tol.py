"""The roll's flat check reads the twin parameter `roll_flat_tol_deg` (docs/slide_twin.md,
"the roll's flat check"): a roll that stops 1.5 deg short of flat leaves the slide after it to
seat the face, which moves that pad's contact beyond its step."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest

import vftwin.plugins_builtin.twin_executors as te
from vftwin.errors import InputError
from vftwin.twin.params import TwinParams


def _ex(tol: float | None, touching: bool = True) -> Any:
    params = TwinParams.from_dict(0, {}, None if tol is None else {"roll_flat_tol_deg": tol})
    return SimpleNamespace(params=params, contacts=lambda side: [object()] if touching else [])


@pytest.mark.parametrize(
    "to_flat,tol,flat",
    [
        (1.0, None, True),  # the default (1.5 deg) takes a face 1 deg short as flat
        (1.0, 0.5, False),
        (0.4, 0.5, True),
        (-2.0, 0.5, True),  # turned past flat counts as arrived
    ],
)
def test_the_flat_check_reads_the_twin_parameter(
    monkeypatch, to_flat: float, tol: float | None, flat: bool
) -> None:
    monkeypatch.setattr(te, "_to_flat_deg", lambda ex, side, face, ccw: to_flat)
    assert te._flat_on(_ex(tol), "right", "3", True) is flat


def test_no_contact_is_never_flat(monkeypatch) -> None:
    monkeypatch.setattr(te, "_to_flat_deg", lambda ex, side, face, ccw: 0.0)
    assert not te._flat_on(_ex(None, touching=False), "right", "3", True)


def test_the_default_and_a_bad_value() -> None:
    assert TwinParams.from_dict(0, {}, None).roll_flat_tol_deg == 1.5
    assert TwinParams.from_dict(0, {}, {"roll_flat_tol_deg": 0.5}).roll_flat_tol_deg == 0.5
    for bad in (0.0, -1.0):
        with pytest.raises(InputError, match="roll_flat_tol_deg"):
            TwinParams.from_dict(0, {}, {"roll_flat_tol_deg": bad})
