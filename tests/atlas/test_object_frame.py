"""An object whose principal axes of inertia are not its own axes (a scanned hull, a prism with
a turned cross-section) is measured in its own frame: Bullet reports a base's pose in the
inertial frame, and the twin's object pose takes that frame back out (vftwin/twin/world.py).
Without it the atlas finds every start grasp of such an object on the wrong faces."""

from __future__ import annotations

import math
import random
import subprocess
import sys

import numpy as np

from vftwin.atlas.run import atlas_object
from vftwin.atlas.sampling import Lattice
from vftwin.model.catalog import Catalog
from vftwin.model.hand import load_hand
from vftwin.twin.shapes import object_shape


def _turned_box(tmp_path) -> str:
    a = math.radians(30.0)
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    corners = np.array([[-0.02, -0.0125], [0.02, -0.0125], [0.02, 0.0125], [-0.02, 0.0125]])
    section = " ".join(f"{x:.6f},{y:.6f}" for x, y in corners @ R.T)
    subprocess.run([sys.executable, "-m", "vftwin.cli.main", "objects", "new", "turned_box",
                    "--prism", section, "--height", "0.05", "--mass", "0.05",
                    "--catalog", str(tmp_path), "--json"], check=True, capture_output=True)
    return str(tmp_path)


def test_a_turned_inertia_frame_keeps_the_start_grasp_on_its_faces(tmp_path):
    obj = Catalog([_turned_box(tmp_path)]).load("turned_box")
    q = object_shape(obj).inertia_orientation
    assert abs(abs(q[3]) - 1.0) > 1e-3  # its principal axes really are turned
    lat = Lattice(obj, load_hand("reference"))
    assert lat.samples(random.Random(0), 1, ["slide"])
    rec = atlas_object(obj, load_hand("reference"), budget=2, seed=0, families=["slide"])
    kinds = [s["outcome"]["kind"] for s in rec["samples"] if s["outcome"]]
    assert kinds and "no_start_grasp" not in kinds
