"""Write a catalog folder of objects the shipped catalog does not have, each with tasks, so
that the planner, the twin, the atlas and campaigns can be run on them like on the paper's:

    python tools/untuned_catalog.py DIR
    vftwin validate --catalog DIR --noise nominal --trials 1 octagon box_25x35x55
    python tools/feasibility_atlas.py octagon scanned_box --catalog DIR

The objects (`vftwin.planner.bench_objects.untuned_specs`): an octagonal prism, a box from a
noisy scan, the exact box of that size, a box of another size and a 45 mm cube. An object
folder that exists already is left alone (exit 2 names it); nothing is half-written.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.planner.bench_objects import untuned_specs  # noqa: E402
from vftwin.storage import atomic_write_text  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="catalog folder to write (created if missing)")
    args = ap.parse_args(argv)
    specs = untuned_specs()
    taken = [s["name"] for s in specs if (args.out / s["name"]).exists()]
    if taken:
        print(f"error: {args.out}: object folder(s) exist already: {', '.join(taken)}",
              file=sys.stderr)
        return 2
    for spec in specs:
        folder = args.out / spec["name"]
        folder.mkdir(parents=True)
        atomic_write_text(folder / "object.json", json.dumps(spec, indent=1) + "\n")
        print(f"{folder}: {len(spec.get('tasks', {}))} tasks")
    return 0


if __name__ == "__main__":
    sys.exit(main())
