"""`describe_object` (for `objects show --json`) and the shipped catalog's generator."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tools.build_catalog import main as build_catalog
from vftwin.authoring.describe import describe_object
from vftwin.model.catalog import Catalog, shipped_catalog

PAPER = [
    "square_prism",
    "rectangular_prism_small",
    "rectangular_prism_curved",
    "rectangular_prism_large",
    "hexagonal_prism_short",
    "hexagonal_prism_tall",
]


@pytest.mark.parametrize("name", PAPER)
def test_description_is_consistent(name: str) -> None:
    obj = Catalog([shipped_catalog()]).load(name)
    d = json.loads(json.dumps(describe_object(obj)))
    assert [f["id"] for f in d["faces"]] == list(obj.faces)
    for f in d["faces"]:
        n, o = np.array(f["normal"]), np.array(f["frame"]["origin"])
        u, v = np.array(f["frame"]["u_axis"]), np.array(f["frame"]["v_axis"])
        assert np.allclose(np.cross(n, u), v, atol=1e-6)
        verts = np.array(f["vertices"])
        uv = np.column_stack([(verts - o) @ u, (verts - o) @ v])
        assert np.allclose(uv, f["polygon"], atol=1e-6)  # polygon = vertices in the frame
        assert (np.abs((verts - o) @ n) < 1e-6).all()
    for p in d["parallel_pairs"]:
        a, b = (next(f for f in d["faces"] if f["id"] == i) for i in p["faces"])
        assert np.allclose(a["normal"], -np.array(b["normal"]), atol=1e-9)
        for dist in p["distal_directions"]:
            assert abs(np.dot(dist, a["normal"])) < 1e-6
    assert ("flat_polygon" in d["faces"][0]) == (name == "rectangular_prism_curved")
    assert {r["name"] for r in d["regions"]} == set(obj.regions)


def test_shipped_catalog_is_up_to_date() -> None:
    assert build_catalog(["--check"]) == 0  # against tests/data/paper_tasks.json
