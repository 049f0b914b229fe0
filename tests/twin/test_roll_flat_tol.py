"""The roll's flat check reads the twin parameter `roll_flat_tol_deg` and its seat check
`roll_seat_tol_deg` (docs/slide_twin.md, "the roll's flat check" and "seating the roll"): a
roll that stops 1.5 deg short of flat leaves the slide after it to seat the face, which moves
that pad's contact beyond its step."""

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


def _seat_ex(seat_tol: float | None) -> Any:
    params = TwinParams.from_dict(
        0, {}, None if seat_tol is None else {"roll_seat_tol_deg": seat_tol}
    )
    return SimpleNamespace(params=params, contacts=lambda side: [object()])


@pytest.mark.parametrize(
    "to_flat,seat_tol,at_stop,seated",
    [
        (1.0, None, False, False),  # flat at 1.5 deg but not seated at the default 0.5
        (0.4, None, False, True),
        (-0.3, None, False, True),  # turned past flat
        (1.0, None, True, True),  # flat, the finger as near its stop as seating may take it
        (2.0, None, True, False),  # not flat: the stop does not end the roll as seated
        (1.0, 1.5, False, True),  # roll_seat_tol_deg >= roll_flat_tol_deg: no seating
    ],
)
def test_the_seat_check(
    monkeypatch, to_flat: float, seat_tol: float | None, at_stop: bool, seated: bool
) -> None:
    monkeypatch.setattr(te, "_to_flat_deg", lambda ex, side, face, ccw: to_flat)
    assert te._seated_on(_seat_ex(seat_tol), "left", "1", False, lambda: at_stop) is seated


def test_the_seat_tolerance_default_and_a_bad_value() -> None:
    assert TwinParams.from_dict(0, {}, None).roll_seat_tol_deg == 0.5
    for bad in (0.0, -1.0):
        with pytest.raises(InputError, match="roll_seat_tol_deg"):
            TwinParams.from_dict(0, {}, {"roll_seat_tol_deg": bad})
