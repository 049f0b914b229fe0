"""The pivot's stage-1 tilt stays small and inside the object's tipping angle (issue 9): with
the pads low in stage 2 only the pads' small friction acts in their plane, so an object tilted
past the angle at which its centre of mass crosses the edge it stands on topples off the pads."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from vftwin.plugins_builtin.twin_executors import PIVOT_TILT, TIP_LEVER, _stable_tilt
from vftwin.twin.grasp_frames import Pose


def _box_ex(depth: float, height: float) -> SimpleNamespace:
    """A box `depth` (y) x 0.025 (x) x `height` (z) standing on the table, centroid at the
    origin of its own frame, placed with its bottom at z = 0."""
    hx, hy, hz = 0.0125, depth / 2, height / 2
    v = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1)
                  for sz in (-1, 1)])
    obj = SimpleNamespace(vertices=v, centroid=np.zeros(3))
    pose = Pose(np.eye(3), np.array([0.0, 0.0, hz]))
    return SimpleNamespace(obj=obj, params=SimpleNamespace(size_scale=1.0),
                           object_pose=lambda: pose)


def _tipping_lever(depth: float, height: float, tilt: float) -> float:
    """Horizontal distance of the centre of mass inside the edge after tilting by `tilt`."""
    return depth / 2 * np.cos(tilt) - height / 2 * np.sin(tilt)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_slender_object_is_tilted_less_than_its_tipping_angle(sign: float) -> None:
    depth, height = 0.01, 0.4  # tips over at 1.43 deg: the full tilt would leave 1.5 mm
    assert _tipping_lever(depth, height, PIVOT_TILT) < TIP_LEVER
    ex = _box_ex(depth, height)
    centre = np.array([0.0, 0.0, 0.3])
    tilt = _stable_tilt(ex, np.array([sign, 0.0, 0.0]), centre)
    assert 0.0 < tilt < PIVOT_TILT
    assert _tipping_lever(depth, height, tilt) >= TIP_LEVER - 1e-9


def test_squat_box_keeps_the_full_tilt() -> None:
    ex = _box_ex(0.04, 0.03)  # tips over at 53 deg: the full (small) tilt
    tilt = _stable_tilt(ex, np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.015]))
    assert tilt == pytest.approx(PIVOT_TILT)
