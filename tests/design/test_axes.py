"""Axes over a hand file's values: parsing, the derived hands, bad input in one line."""

from __future__ import annotations

import pytest

from vftwin.design.axes import (
    derive_hand,
    grid,
    hand_problem,
    normalised_change,
    numeric_paths,
    parse_axes,
)
from vftwin.design.sweep import load_base
from vftwin.errors import InputError


@pytest.fixture
def base() -> dict:
    return load_base("reference")


def test_relative_and_absolute_axes(base: dict) -> None:
    palm, mu = parse_axes(["palm_width=0.5:1.5:3", "friction.high=1.2,2.0"], base)
    assert palm.values == pytest.approx((0.03, 0.06, 0.09)) and palm.factors == (0.5, 1.0, 1.5)
    assert mu.values == (1.2, 2.0) and mu.factors is None
    hands = grid([palm, mu])
    assert len(hands) == 6 and hands[1] == {"palm_width": 0.03, "friction.high": 2.0}
    h = derive_hand(base, hands[1])
    assert h["palm_width"] == 0.03 and h["friction"] == {"high": 2.0, "low": 0.05}
    assert base["palm_width"] == 0.06 and hand_problem(h) is None  # the base is untouched
    assert normalised_change(base, hands[1]) == pytest.approx((0.25 + (0.4 / 1.6) ** 2) ** 0.5)


def test_a_physics_default_is_an_axis_too(base: dict) -> None:
    assert "physics.pivot_max_skew" in numeric_paths(base)
    (a,) = parse_axes(["pads.pad_stiffness=0.5:1:2"], base)
    assert a.values == (400.0, 800.0)


@pytest.mark.parametrize(
    "text, words",
    [
        ("palm_widht=1:2:3", "unknown hand value 'palm_widht' (valid: d_max,"),
        ("evidence.friction.high=1", "unknown hand value"),
        ("name=1", "unknown hand value"),
        ("palm_width", "expected PATH="),
        ("palm_width=0:1:3", "factors > 0"),
        ("palm_width=a,b", "expected LO:HI:N"),
    ],
)
def test_bad_axes_are_one_line(base: dict, text: str, words: str) -> None:
    with pytest.raises(InputError, match="^--axis") as e:
        parse_axes([text], base)
    assert words in str(e.value) and "\n" not in str(e.value)


def test_an_implausible_hand_is_named(base: dict) -> None:
    h = derive_hand(base, {"d_max": 0.2})  # longer than the finger
    assert "d_max" in (hand_problem(h) or "")


def test_bad_axis_on_the_command_line_exits_2_and_writes_nothing(cli, tmp_path) -> None:
    out = tmp_path / "s"
    code, stdout, stderr = cli(
        "design", "sweep", "--axis", "palm.width=1:2:2", "--object", "square_prism", "--out", out
    )
    assert code == 2 and stdout == ""
    assert len(stderr.strip().splitlines()) == 1 and "valid: d_max" in stderr
    assert not out.exists()


def test_an_actuated_palm_is_an_axis_too() -> None:
    """palm_actuation's speed, step, force and both ends of its range are axes of a base hand
    with an actuated palm; a derived hand changes only that value (a fresh range list)."""
    act = load_base("reference_actuated_palm")
    paths = numeric_paths(act)
    for p in (
        "palm_actuation.speed",
        "palm_actuation.step",
        "palm_actuation.force",
        "palm_actuation.range.0",
        "palm_actuation.range.1",
    ):
        assert p in paths, p
    top, speed = parse_axes(
        ["palm_actuation.range.1=0.07,0.12", "palm_actuation.speed=0.5:2:2"], act
    )
    assert top.values == (0.07, 0.12) and speed.values == pytest.approx((0.005, 0.02))
    hands = [derive_hand(act, v) for v in grid([top, speed])]
    assert [h["palm_actuation"]["range"] for h in hands] == [[0.03, 0.07]] * 2 + [[0.03, 0.12]] * 2
    assert [h["palm_actuation"]["speed"] for h in hands] == pytest.approx([0.005, 0.02] * 2)
    assert all(hand_problem(h) is None for h in hands)
    assert act["palm_actuation"]["range"] == [0.03, 0.09]  # the base is untouched
    low = derive_hand(act, {"palm_actuation.range.0": 0.1})  # above the range's max
    assert "palm range" in (hand_problem(low) or "")


def test_palm_actuation_axes_on_a_fixed_palm_say_why(base: dict) -> None:
    with pytest.raises(InputError, match="need a base hand with an actuated palm"):
        parse_axes(["palm_actuation.speed=1:2:2"], base)
