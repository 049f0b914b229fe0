"""Fixtures for the authoring tests: a temporary catalog and the real CLI entry point."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest


def box_cloud(size: tuple[float, float, float], n: int, noise: float, seed: int) -> np.ndarray:
    """Points spread uniformly over a box's surface, plus Gaussian noise (m)."""
    rng = np.random.default_rng(seed)
    w, d, h = size
    areas = np.array([d * h, d * h, w * h, w * h, w * d, w * d])
    face = rng.choice(6, n, p=areas / areas.sum())
    pts = (rng.random((n, 3)) - 0.5) * np.array(size)
    for k in range(6):
        ax, sign = k // 2, 1 if k % 2 == 0 else -1
        pts[face == k, ax] = sign * size[ax] / 2
    return pts + rng.normal(0.0, noise, pts.shape)


@pytest.fixture
def tmp_catalog(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    cat = tmp_path / "catalog"
    cat.mkdir()
    monkeypatch.delenv("VFTWIN_CATALOG", raising=False)
    return cat



def snapshot(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }
