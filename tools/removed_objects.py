"""Author the objects the paper removed from its experiments, as a user would (the authoring
CLI, docs/first-object.md), into a catalog folder, so that a design sweep can include them:

  python tools/removed_objects.py DIR        # then: vftwin design sweep --catalog DIR ...

* thin_prism: 10 x 40 x 60 mm, 24 g (1 g/cm3, the paper's prisms' density: 50 g for 50 cm3).
  "Thin prisms ... could not be manipulated at all" (Sahin, Spiers and Calli).
* box_60: a 60 mm cube, 100 g (a 3-D print at about half infill; solid it would be 216 g),
  one of the "moderately large objects" the paper removed.
* slab_15: 15 x 50 x 70 mm, 52.5 g: a thin prism of another length-to-width ratio (the paper:
  "for objects with certain length to width ratios, it is not always possible to exert
  enough moment to initiate the within-hand rotation").

Tasks: rotate a quarter turn onto the other pair of side faces (both ways for the thin prism),
and a quarter turn with the fingers pointing down onto the top and bottom faces. A face's
goal region covers its upper two thirds. Objects already in DIR are left as they are.
"""

from __future__ import annotations

import sys
from pathlib import Path

# name, box size (m), mass (kg), [(task, left face, distal, d, z, (goal face, rect)...)]
Rect = tuple[float, float, float, float]


def _upper(w: float, h: float) -> Rect:
    """The upper two thirds of a w x h side face, in its frame (centre origin, v up)."""
    return (-w / 2, -h / 6, w / 2, h / 2)


OBJECTS: list[tuple[str, tuple[float, float, float], float, str]] = [
    ("thin_prism", (0.01, 0.04, 0.06), 0.024,
     "thin prism 10 x 40 x 60 mm (removed from the paper's experiments: too thin)"),
    ("box_60", (0.06, 0.06, 0.06), 0.1,
     "60 mm cube, 100 g (removed from the paper's experiments: too large)"),
    ("slab_15", (0.015, 0.05, 0.07), 0.0525,
     "thin prism 15 x 50 x 70 mm (removed from the paper's experiments: too thin)"),
]


def commands(name: str, size: tuple[float, float, float]) -> list[list[str]]:
    """The `vftwin` argument lists that add the object's regions and tasks."""
    sx, sy, sz = size
    regions = {  # box faces: 1 -y, 2 +x, 3 +y, 4 -x (each u along the bottom edge, v up)
        "up1": ("1", _upper(sx, sz)), "up3": ("3", _upper(sx, sz)),
        "up2": ("2", _upper(sy, sz)), "up4": ("4", _upper(sy, sz)),
        "top": ("5", (-sx / 2, -sy / 2, sx / 2, sy / 2)),
        "bottom": ("6", (-sx / 2, -sy / 2, sx / 2, sy / 2)),
    }
    d = round(min(0.1, 0.13 - max(sx, sy) - 0.005), 3)  # the whole face under the pad
    tasks = [
        ("across", "4", "0,1,0", ("up1", "up3")),  # held by the +-x faces, onto the +-y ones
        ("along", "1", "-1,0,0", ("up2", "up4")),  # held by the +-y faces, onto the +-x ones
        ("down", "4", "0,0,-1", ("top", "bottom")),  # fingers down, onto top and bottom
    ]
    out = [["regions", "add", name, r, "--face", face, "--rect", *[f"{x:g}" for x in rect]]
           for r, (face, rect) in regions.items()]
    for task, left, distal, goals in tasks:
        z = "0.01" if distal != "0,0,-1" else "0"
        out.append(["tasks", "add", name, task, "--left-face", left, "--distal", distal,
                    "--d-left", f"{d:g}", "--d-right", f"{d:g}", "--z", z,
                    *[x for g in goals for x in ("--goal", g)]])
    return out


def author(catalog: Path) -> list[str]:
    """Author the objects missing from `catalog`; the task ids of all of them."""
    from vftwin.cli.main import main
    from vftwin.model.catalog import Catalog

    catalog.mkdir(parents=True, exist_ok=True)
    have = set(Catalog([catalog]).names()) if any(catalog.iterdir()) else set()
    for name, size, mass, description in OBJECTS:
        if name in have:
            continue
        runs = [["objects", "new", name, "--box", *[f"{x:g}" for x in size], "--mass",
                 f"{mass:g}", "--description", description], *commands(name, size)]
        for args in runs:
            rc = main([*args, "--catalog", str(catalog)])
            if rc != 0:
                raise SystemExit(f"`vftwin {' '.join(args)}` failed (exit {rc})")
    cat = Catalog([catalog])
    return [t for name, *_ in OBJECTS for t in cat.task_ids(name)]


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit("usage: python tools/removed_objects.py CATALOG_DIR")
    print("\n".join(author(Path(sys.argv[1]))))
