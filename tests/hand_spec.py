"""A whole hand spec for fake plans: the pre-calibration hand (pad friction 1.0 / 0.05), which
the twin's `TwinParams.from_dict` reads through `Hand` like any plan's."""

from __future__ import annotations

import json

from vftwin.model.hand import HANDS_DIR

HAND_SPEC = json.loads((HANDS_DIR / "reference-uncalibrated.json").read_text())
