"""The controller runs on a robot's computer: a decision never imports PyBullet nor the twin.

`data/square_prism_2_measured.json`: a state the twin measured at the start grasp of
square_prism/2 with the object 5 mm off along the fingers (`grasp_offset` [0, -0.005, 0])."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

STATE = Path(__file__).parent / "data" / "square_prism_2_measured.json"


def test_a_decision_imports_no_pybullet() -> None:
    code = ("import sys, json; from vftwin.control import Controller; "
            f"d = Controller('square_prism/2').next(json.load(open({str(STATE)!r}))); "
            "print(json.dumps([d.action, d.record['replanned'], sorted(m for m in sys.modules "
            "if m == 'pybullet' or m.startswith('vftwin.twin'))]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert json.loads(out) == ["step", True, []]
