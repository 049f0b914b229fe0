"""Rebuild the shipped catalog (`objects/`) from the paper's task file.

    python tools/build_catalog.py [--paper ../shared/bench/paper_tasks.json] [--out objects] [--check]

Faces, goal regions, start grasps and reference plans come from the paper task file; the face
vertices are re-ordered counter-clockwise seen from outside (the catalog's convention) and goal
polygons are expressed in each face's 2-D frame. Masses assume solid-ish PLA prints at
`DENSITY`. Meshes and previews are made by the authoring code when it is installed.
With `--check` nothing is written; the exit status is 1 when a file would change.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.model.objects import object_from_spec  # noqa: E402
from vftwin.storage import atomic_write_text  # noqa: E402

DENSITY = 1000.0  # kg/m^3: PLA (1240) printed with ~80 % infill; an assumption, not published
OBJECT_FRICTION = 1.0  # PyBullet lateral friction of the object (pad x object = contact)
CURVED_RADIUS = 0.004  # m: corner radius of the curved prism's long edges (not published)

SIZES = {
    "square_prism": {"kind": "box", "size": [0.025, 0.025, 0.08]},
    "rectangular_prism_small": {"kind": "box", "size": [0.03, 0.02, 0.04]},
    "rectangular_prism_curved": {
        "kind": "box",
        "size": [0.03, 0.02, 0.08],
        "round_edges": CURVED_RADIUS,
        "note": "long (z) edges rounded in the twin's mesh; the planner uses the flat faces "
        "of the bounding box as the faces (radius chosen by us: not published)",
    },
    "rectangular_prism_large": {"kind": "box", "size": [0.04, 0.03, 0.05]},
    "hexagonal_prism_short": {"kind": "regular_prism", "sides": 6, "side": 0.02, "height": 0.03},
    "hexagonal_prism_tall": {"kind": "regular_prism", "sides": 6, "side": 0.02, "height": 0.08},
}


def _r(x: float) -> float:
    return float(round(float(x), 7)) + 0.0


def ccw_outside(vertices: np.ndarray, normal: np.ndarray) -> np.ndarray:
    c = vertices.mean(axis=0)
    area_vec = np.zeros(3)
    for i in range(len(vertices)):
        area_vec += np.cross(vertices[i] - c, vertices[(i + 1) % len(vertices)] - c)
    return vertices if area_vec @ normal > 0 else vertices[::-1]


def build_object(name: str, pobj: dict, tasks: list[dict]) -> dict:
    faces = {}
    for fid, f in pobj["faces"].items():
        n = np.array(f["normal"], dtype=float)
        n = n / np.linalg.norm(n)
        v = ccw_outside(np.array(f["vertices"], dtype=float), n)
        faces[fid] = {"normal": [_r(x) for x in n], "vertices": [[_r(x) for x in p] for p in v]}
    spec = {
        "schema": "vftwin-object/1",
        "name": name,
        "description": f"{pobj['paper_name']} (Sahin, Spiers and Calli), faces and goal regions "
        "as the authors defined them",
        "shape": SIZES.get(name, {"kind": "mesh"}),
        "mass": 1.0,  # replaced below from the volume
        "friction": OBJECT_FRICTION,
        "faces": faces,
        "regions": {},
        "tasks": {},
    }
    model = object_from_spec(spec)
    spec["mass"] = _r(round(model.volume * DENSITY, 4))
    regions = {}
    for gset, per_face in sorted(pobj["goal_sets"].items()):
        for fid, pts in sorted(per_face.items()):
            face = model.faces[fid]
            p2 = face.to_2d(np.array(pts, dtype=float))
            regions[f"goal{gset}_f{fid}"] = {
                "face": fid,
                "polygon": [[_r(x) for x in p] for p in p2],
            }
    spec["regions"] = regions
    for t in tasks:
        st = t["start"]
        ref = dict(t["reference"])
        ref["source"] = "authors' planner (weighted A*, f = g + 100 h) on this kind of machine"
        spec["tasks"][t["id"].split("/", 1)[1]] = {
            "start": {
                "left_face": st["left"]["face"],
                "right_face": st["right"]["face"],
                "distal": [float(x) for x in st["left"]["distal"]],
                "d_left": st["d_left"],
                "d_right": st["d_right"],
                "z": st["z"],
            },
            "goals": sorted(k for k in regions if k.startswith(f"goal{t['goal_set']}_")),
            "reference": ref,
        }
    object_from_spec(spec)  # validate everything once more
    return spec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paper", type=Path, default=ROOT.parent / "shared/bench/paper_tasks.json")
    ap.add_argument("--out", type=Path, default=ROOT / "objects")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args(argv)
    paper = json.loads(a.paper.read_text())
    changed = []
    for name, pobj in paper["objects"].items():
        tasks = [t for t in paper["tasks"] if t["object"] == name]
        spec = build_object(name, pobj, tasks)
        text = json.dumps(spec, indent=1) + "\n"
        f = a.out / name / "object.json"
        old = f.read_text() if f.exists() else None
        if old != text:
            changed.append(str(f))
            if not a.check:
                atomic_write_text(f, text)
    for c in changed:
        print(("would change " if a.check else "wrote ") + c)
    if not changed:
        print("catalog up to date")
    return 1 if (a.check and changed) else 0


if __name__ == "__main__":
    raise SystemExit(main())
