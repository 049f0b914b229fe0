"""geometry.unique_rows gives what np.unique(axis=0) gives (it replaced it in ObjectModel, to
keep numpy.ma out of a plan's start-up)."""

from __future__ import annotations

import numpy as np

from vftwin.authoring.build import object_from_spec
from vftwin.model.catalog import Catalog
from vftwin.model.geometry import unique_rows
from vftwin.planner import bench_objects


def _same(a: np.ndarray) -> bool:
    u, v = np.unique(a, axis=0), unique_rows(a)
    return u.shape == v.shape and bool((u == v).all() and (np.signbit(u) == np.signbit(v)).all())


def test_objects_vertices_as_np_unique_gives_them():
    cat = Catalog()
    objs = [cat.load(n) for n in ("square_prism", "hexagonal_prism_tall",
                                  "rectangular_prism_curved")]
    rng = np.random.default_rng(11)
    for i in range(25):
        fam = bench_objects.FAMILIES[i % len(bench_objects.FAMILIES)]
        objs.append(object_from_spec(bench_objects.random_object(f"r{i}", fam, rng)))
    for o in objs:
        stack = np.round(np.vstack([f.vertices for f in o.faces.values()]), 9)
        assert _same(stack), o.name
        assert (o.vertices == np.unique(stack, axis=0)).all()


def test_rows_sorted_and_deduplicated():
    rng = np.random.default_rng(3)
    for _ in range(200):
        a = rng.integers(-2, 3, size=(int(rng.integers(1, 30)), 3)).astype(float) * 0.01
        assert (unique_rows(a) == np.unique(a, axis=0)).all()
    assert unique_rows(np.zeros((0, 3))).shape == (0, 3)
