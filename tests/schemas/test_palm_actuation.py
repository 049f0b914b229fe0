"""The hand file's palm_actuation block and the one home of the hand's values (issue 33, 30)."""

from __future__ import annotations

import copy
import dataclasses
import json

import pytest

from vftwin.errors import InputError
from vftwin.model.hand import HANDS_DIR, Hand, hand_from_spec, load_hand
from vftwin.schemas.hand import PadTwin, PhysicsLimits
from vftwin.twin.params import TwinParams

REF = json.loads((HANDS_DIR / "reference.json").read_text())
PALM = {"range": [0.03, 0.09], "speed": 0.01, "force": 40.0, "step": 0.01}


def with_palm(**block: object) -> dict:
    spec = copy.deepcopy(REF)
    spec["palm_actuation"] = {**PALM, **block}
    return spec


def test_fixed_palm_file_has_no_drive() -> None:
    assert load_hand("reference").palm_actuation is None
    assert not load_hand("reference").actuated


def test_shipped_actuated_hand_reads_its_block() -> None:
    h = load_hand("reference_actuated_palm")
    assert h.actuated and h.palm_actuation is not None
    pa = h.palm_actuation
    assert (pa.lo, pa.hi, pa.speed, pa.force, pa.step) == (0.03, 0.09, 0.01, 40.0, 0.01)
    # everything else is the reference hand's
    ref = load_hand("reference")
    assert dataclasses.replace(h, name=ref.name, palm_actuation=None) == ref


@pytest.mark.parametrize(
    ("block", "words"),
    [
        ({"range": [0.09, 0.03]}, "min below max"),
        ({"step": 0.2}, "step of at most the range"),
        ({"speed": 0.0}, "speed"),
        ({"force": -1.0}, "force"),
        ({"range": [0.07, 0.09]}, "outside palm_actuation.range"),
    ],
)
def test_bad_palm_block_is_one_line(block: dict, words: str) -> None:
    with pytest.raises(InputError, match=words) as e:
        hand_from_spec(with_palm(**block), "h.json")
    assert "\n" not in str(e.value)


def test_hand_takes_every_schema_value_under_its_name() -> None:
    """A new physics or pads field in the schema reaches Hand without a copy by hand
    (Hand.from_record fails on a field Hand lacks), and Hand keeps no default of its own."""
    h = load_hand("reference")
    for rec in (PhysicsLimits, PadTwin):
        for name in rec.model_fields:
            assert hasattr(h, name)
    own_defaults = {
        f.name
        for f in dataclasses.fields(Hand)
        if f.default is not dataclasses.MISSING and f.default is not None
    }
    assert not own_defaults
    spec = copy.deepcopy(REF)
    spec["physics"]["slide_max_skew"] = 0.3
    spec["pads"] = {"pad_model": "dual-surface", "pad_stiffness": 500.0}
    h2 = hand_from_spec(spec)
    assert h2.slide_max_skew == 0.3
    tp = TwinParams.from_dict(0, spec, None)
    assert (tp.pad_model, tp.pad_stiffness, tp.pad_mu_high) == ("dual-surface", 500.0, 1.6)
    assert TwinParams.from_dict(0, h2, None) == tp
    # a physics block without a value: the schema's default, in the planner and the twin
    del spec["physics"]["move_grip_fraction"]
    default = PhysicsLimits.model_fields["move_grip_fraction"].default
    assert hand_from_spec(spec).move_grip_fraction == default
    assert TwinParams.from_dict(0, spec, None).move_grip_fraction == default
