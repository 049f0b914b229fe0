"""Bounded work on big input: a size limit on files read, output linear in the input.

Times and memory are measured and printed (`pytest -s`), never asserted: medians of three
runs, as ratios against `objects show` of the largest shipped object in the same run.
"""

from __future__ import annotations

import json
import shutil
import statistics
import time
import tracemalloc
from pathlib import Path

from tests.schemas.conftest import SHIPPED


def largest_shipped() -> Path:
    return max(SHIPPED.glob("*/object.json"), key=lambda p: p.stat().st_size)


def put(cat: Path, spec: dict, text: str | None = None) -> None:
    folder = cat / spec["name"]
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "object.json").write_text(text if text is not None else json.dumps(spec))
    shutil.copy(SHIPPED / "square_prism" / "mesh.obj", folder / "mesh.obj")


def measure(cli, *argv: object) -> tuple[float, float, int, str, str]:
    """Median wall time (s) of 3 runs, peak Python memory (MB) of one, exit, stdout, stderr."""
    times = []
    for _ in range(3):
        t = time.perf_counter()
        code, out, err = cli(*argv)
        times.append(time.perf_counter() - t)
    tracemalloc.start()
    cli(*argv)
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    return statistics.median(times), peak, code, out, err


def test_a_50_mb_object_is_refused_by_the_limit(cli, tmp_path: Path) -> None:
    src = largest_shipped()
    spec = json.loads(src.read_text())
    spec.pop("preview", None)
    base_cat, big_cat = tmp_path / "base", tmp_path / "big"
    put(base_cat, spec)
    huge = dict(spec, description="x" * (50 * 2**20))
    put(big_cat, huge)
    assert (big_cat / spec["name"] / "object.json").stat().st_size > 50 * 2**20
    t0, m0, code0, _, err0 = measure(cli, "objects", "show", spec["name"], "--catalog", base_cat)
    t1, m1, code1, _, err1 = measure(cli, "objects", "show", spec["name"], "--catalog", big_cat)
    assert code0 == 0, err0
    assert code1 == 2 and "larger than the limit of 16 MB" in err1
    assert len(err1.strip().splitlines()) == 1
    print(f"\nobjects show {src.parent.name} ({src.stat().st_size} B): {t0 * 1e3:.1f} ms, "
          f"peak {m0:.2f} MB; 50 MB object.json: {t1 * 1e3:.1f} ms ({t1 / t0:.2f}x), "
          f"peak {m1:.2f} MB")


def test_output_is_linear_in_the_description(cli, tmp_path: Path) -> None:
    spec = json.loads((SHIPPED / "square_prism" / "object.json").read_text())
    spec.pop("preview")
    runs = {}
    for n in (250_000, 1_000_000):  # the largest description the schema allows
        cat = tmp_path / str(n)
        put(cat, dict(spec, description="d" * n))
        t, _, code, out, err = measure(cli, "objects", "show", "square_prism", "--catalog", cat)
        assert code == 0, err
        runs[n] = (t, len(out) - n)
    (t_small, extra_small), (t_big, extra_big) = runs[250_000], runs[1_000_000]
    assert extra_small == extra_big  # the description printed once, as it is: no wrapping
    print(f"\nobjects show, description 0.25 M -> 1 M chars (4x): {t_small * 1e3:.1f} -> "
          f"{t_big * 1e3:.1f} ms ({t_big / t_small:.2f}x)")


def test_too_many_faces_are_refused_before_the_geometry(cli, tmp_path: Path) -> None:
    spec = json.loads((SHIPPED / "square_prism" / "object.json").read_text())
    spec.pop("preview")
    face = spec["faces"]["1"]
    spec["faces"] = {str(i): face for i in range(1, 1002)}
    put(tmp_path, spec)
    code, _, err = cli("objects", "show", "square_prism", "--catalog", tmp_path)
    assert code == 2 and "faces: expected at most 1000 entries" in err, err
