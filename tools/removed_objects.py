"""Author the objects the paper removed from its experiments, as a user would (the authoring
CLI, docs/first-object.md), into a catalog folder, so that a design sweep can include them;
and search their tasks for those that only an actuated palm can do:

  python tools/removed_objects.py DIR                    # then: vftwin design sweep --catalog DIR
  python tools/removed_objects.py --search DIR [--object NAME] [--out FILE.jsonl]

* thin_prism: 10 x 40 x 60 mm, 24 g (1 g/cm3, the paper's prisms' density: 50 g for 50 cm3).
  "Thin prisms ... could not be manipulated at all" (Sahin, Spiers and Calli).
* box_60: a 60 mm cube, 100 g (a 3-D print at about half infill; solid it would be 216 g),
  one of the "moderately large objects" the paper removed.
* slab_15: 15 x 50 x 70 mm, 52.5 g: a thin prism of another length-to-width ratio (the paper:
  "for objects with certain length to width ratios, it is not always possible to exert
  enough moment to initiate the within-hand rotation").
* thin_prism_tall: 10 x 40 x 100 mm, 40 g: the thin prism tall enough to pivot (a pivot needs
  the pad centre 60 mm above the table).
* box_tall: 60 x 30 x 100 mm, 83 g (half infill, as box_60): a larger box tall enough to
  pivot.

Tasks of the first three: rotate a quarter turn onto the other pair of side faces (both ways),
and a quarter turn with the fingers pointing down onto the top and bottom faces. A face's
goal region `up<face>` covers its upper two thirds. The tall objects have also the regions
`strip<face>`, the top 20 mm of a side face: narrower than the pad (30 mm), so only a pivot
(which turns the face's top toward the palm) brings a contact into it; their tasks
(`TALL_TASKS`) are those `--search` found. Objects already in DIR are left as they are.

`--search` plans generated tasks of each object (starts on its side faces over a grid of d
and z; goals its region pairs) with every fixed palm of the design sweep (30 to 90 mm) and
with the actuated palm (vftwin/data/hands/reference_actuated_palm.json), and prints, one
JSON line each, the tasks the actuated palm solves and no fixed palm does (docs/design.md).
"""

from __future__ import annotations

import argparse
import copy
import itertools
import json
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

Rect = tuple[float, float, float, float]
Vec = tuple[float, float, float]
STRIP = 0.02  # m: the strip regions' height, below the pad height (0.03 m)
WIDTHS = (0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09)  # the sweep's palms: 0.5-1.5 x 60 mm
ACTUATED_HAND = "reference_actuated_palm"


def _upper(w: float, h: float) -> Rect:
    """The upper two thirds of a w x h side face, in its frame (centre origin, v up)."""
    return (-w / 2, -h / 6, w / 2, h / 2)


def _strip(w: float, h: float) -> Rect:
    """The top STRIP of a w x h side face."""
    return (-w / 2, h / 2 - STRIP, w / 2, h / 2)


# name, box size (m), mass (kg), description, extra regions
OBJECTS: list[tuple[str, tuple[float, float, float], float, str]] = [
    (
        "thin_prism",
        (0.01, 0.04, 0.06),
        0.024,
        "thin prism 10 x 40 x 60 mm (removed from the paper's experiments: too thin)",
    ),
    (
        "box_60",
        (0.06, 0.06, 0.06),
        0.1,
        "60 mm cube, 100 g (removed from the paper's experiments: too large)",
    ),
    (
        "slab_15",
        (0.015, 0.05, 0.07),
        0.0525,
        "thin prism 15 x 50 x 70 mm (removed from the paper's experiments: too thin)",
    ),
    (
        "thin_prism_tall",
        (0.01, 0.04, 0.1),
        0.04,
        "thin prism 10 x 40 x 100 mm (a thin prism as the paper removed, tall enough to pivot)",
    ),
    (
        "box_tall",
        (0.06, 0.03, 0.1),
        0.083,
        "box 60 x 30 x 100 mm, 83 g (a larger object as the paper removed, tall enough to pivot)",
    ),
]
TALL = {"thin_prism_tall", "box_tall"}

# the tasks of the tall objects: name, left face, distal, d_left, d_right, z, goals
# (found by --search; docs/design.md)
TALL_TASKS: dict[str, list[tuple[str, str, Vec, float, float, float, tuple[str, ...]]]] = {
    # held by the 40 mm faces (fixed palms of 60-90 mm hold the start, 30-50 mm do not), a
    # quarter turn onto the 10 mm faces, then a pivot onto their top strips: the pivot needs
    # the fingers near parallel, a 50 mm palm
    "thin_prism_tall": [("pivot_strip", "1", (-1, 0, 0), 0.07, 0.11, 0.0, ("strip2", "strip4"))],
    # held by the 60 mm faces: the quarter turn onto the 30 mm faces needs a 90 mm palm at
    # these d, the pivot onto their top strips a 70 mm one
    "box_tall": [("pivot_strip", "2", (0, -1, 0), 0.09, 0.09, 0.035, ("strip1", "strip3"))],
}
_FACES = {"1": "3", "3": "1", "2": "4", "4": "2"}  # side faces: 1 -y, 2 +x, 3 +y, 4 -x


def regions(name: str, size: tuple[float, float, float]) -> dict[str, tuple[str, Rect]]:
    sx, sy, sz = size
    out = {  # box faces: 1 -y, 2 +x, 3 +y, 4 -x (each u along the bottom edge, v up)
        "up1": ("1", _upper(sx, sz)),
        "up3": ("3", _upper(sx, sz)),
        "up2": ("2", _upper(sy, sz)),
        "up4": ("4", _upper(sy, sz)),
        "top": ("5", (-sx / 2, -sy / 2, sx / 2, sy / 2)),
        "bottom": ("6", (-sx / 2, -sy / 2, sx / 2, sy / 2)),
    }
    if name in TALL:
        out |= {f"strip{f}": (f, _strip(sx if f in "13" else sy, sz)) for f in "1234"}
    return out


def tasks(
    name: str, size: tuple[float, float, float]
) -> list[tuple[str, str, Vec, float, float, float, tuple[str, ...]]]:
    if name in TALL:
        return TALL_TASKS[name]
    d = round(min(0.1, 0.13 - max(size[0], size[1]) - 0.005), 3)  # the whole face under the pad
    return [
        ("across", "4", (0, 1, 0), d, d, 0.01, ("up1", "up3")),  # held by x faces, onto y
        ("along", "1", (-1, 0, 0), d, d, 0.01, ("up2", "up4")),  # held by y faces, onto x
        ("down", "4", (0, 0, -1), d, d, 0.0, ("top", "bottom")),  # fingers down, top/bottom
    ]


def _vec(v: Vec) -> str:
    return ",".join(f"{x:g}" for x in v)


def commands(name: str, size: tuple[float, float, float]) -> list[list[str]]:
    """The `vftwin` argument lists that add the object's regions and tasks."""
    out = [
        ["regions", "add", name, r, "--face", face, "--rect", *[f"{x:g}" for x in rect]]
        for r, (face, rect) in regions(name, size).items()
    ]
    for task, left, distal, dl, dr, z, goals in tasks(name, size):
        out.append(
            [
                "tasks",
                "add",
                name,
                task,
                "--left-face",
                left,
                "--distal",
                _vec(distal),
                "--d-left",
                f"{dl:g}",
                "--d-right",
                f"{dr:g}",
                "--z",
                f"{z:g}",
                *[x for g in goals for x in ("--goal", g)],
            ]
        )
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
        runs = [
            [
                "objects",
                "new",
                name,
                "--box",
                *[f"{x:g}" for x in size],
                "--mass",
                f"{mass:g}",
                "--description",
                description,
            ],
            *commands(name, size),
        ]
        for args in runs:
            rc = main([*args, "--catalog", str(catalog)])
            if rc != 0:
                raise SystemExit(f"`vftwin {' '.join(args)}` failed (exit {rc})")
    cat = Catalog([catalog])
    return [t for name, *_ in OBJECTS for t in cat.task_ids(name)]


# -- the search: tasks that no fixed palm of the sweep does -----------------------------------


def _horizontal_distals(face: str) -> list[Vec]:
    """The two horizontal directions in a side face (hand normal vertical)."""
    return [(1, 0, 0), (-1, 0, 0)] if face in "13" else [(0, 1, 0), (0, -1, 0)]


def candidates(
    name: str, size: tuple[float, float, float], grid: float = 0.02
) -> Iterator[tuple[str, str, Vec, float, float, float, tuple[str, str]]]:
    """Tasks to try: starts on the side faces 1 and 2 (their mirror images on 3 and 4 are the
    same tasks of a box), distal horizontal either way, d_left and d_right on a `grid` from
    d_min (0.03 m), z from the face's centre up to the pad's top at the object's top; goals:
    each kind of region (up, strip) on the other pair of side faces, and top/bottom."""
    sz = size[2]
    ds = [round(0.03 + grid * i, 3) for i in range(int(0.09 / grid + 1e-9) + 1)]
    zs = [round(z, 3) for z in (0.0, sz / 2 - 0.025, sz / 2 - 0.015) if z >= 0]
    have = regions(name, size)
    for left in ("1", "2"):
        other = ("2", "4") if left == "1" else ("1", "3")
        goals = [
            (f"{k}{other[0]}", f"{k}{other[1]}")
            for k in ("up", "strip")
            if f"{k}{other[0]}" in have
        ] + [("top", "bottom")]
        for distal in _horizontal_distals(left):
            for dl, dr, z in itertools.product(ds, ds, sorted(set(zs))):
                for g in goals:
                    yield (
                        f"{left}_{'xy'[left == '1']}{_vec(distal)}_{dl:g}_{dr:g}_{z:g}_{g[0]}",
                        left,
                        distal,
                        dl,
                        dr,
                        z,
                        g,
                    )


def _fixed_hand(width: float) -> Any:
    from vftwin.model.hand import HANDS_DIR, hand_from_spec
    from vftwin.storage import read_json

    spec = copy.deepcopy(read_json(HANDS_DIR / "reference.json", "hand file"))
    spec["palm_width"] = width
    spec["name"] = f"reference-palm-{width * 1000:.0f}mm"
    return hand_from_spec(spec, f"reference hand, palm {width:g} m")


def twin_check(catalog: Path, row: dict[str, Any], name: str) -> dict[str, Any]:
    """Author a found task into the catalog as OBJECT/NAME, plan it with the actuated palm
    and run the plan once in the nominal twin: dropped, drop step and reason, the overlaps
    measured and predicted (the gate of `vftwin simulate --gate`: kept and each overlap at
    most 0.1 below its prediction)."""
    from vftwin.campaign.gate import trial_gate
    from vftwin.cli.main import main as cli
    from vftwin.planner.api import plan
    from vftwin.twin.trial import run_trial

    obj = row["object"]
    args = [
        "tasks",
        "add",
        obj,
        name,
        "--left-face",
        row["left_face"],
        "--distal",
        _vec(row["distal"]),
        "--d-left",
        f"{row['d_left']:g}",
        "--d-right",
        f"{row['d_right']:g}",
        "--z",
        f"{row['z']:g}",
        "--hand",
        ACTUATED_HAND,
        "--force",
        "--catalog",
        str(catalog),
        *[x for g in row["goals"] for x in ("--goal", g)],
    ]
    if cli(args) != 0:
        return {"error": f"`vftwin {' '.join(args)}` failed"}
    p = plan(f"{obj}/{name}", catalog_dirs=[catalog], hand=ACTUATED_HAND)
    if p.status != "solved":
        return {"error": f"planned {p.status} through the catalog"}
    r = run_trial(p, arm="panda", seed=0, params=None)
    gate = trial_gate(r)
    return {
        "task": f"{obj}/{name}",
        "dropped": r["dropped"],
        "drop_step": r.get("drop_step"),
        "drop_reason": r.get("drop_reason"),
        "overlap": r["final"]["overlap"],
        "passed": gate["passed"],
        "reasons": gate["reasons"],
    }


def search(
    catalog: Path,
    names: list[str],
    time_limit: float = 20.0,
    grid: float = 0.02,
    emit: Any = print,
    twin: bool = False,
) -> list[dict[str, Any]]:
    """Plan each candidate task with every fixed palm of WIDTHS that holds its start (until
    one solves it) and, when none does, with the actuated palm; the tasks only the latter
    solves, each as a dict (also passed to `emit` as they are found; with `twin`, each also
    checked once in the nominal twin: `twin_check`)."""
    from vftwin.errors import VftwinError
    from vftwin.model.catalog import Catalog
    from vftwin.model.hand import load_hand
    from vftwin.model.objects import StartGrasp, Task
    from vftwin.planner import reuse
    from vftwin.planner.api import solve
    from vftwin.planner.problem import build_problem

    ctx = reuse.PlanningContext()
    fixed = {w: _fixed_hand(w) for w in WIDTHS}
    act = load_hand(ACTUATED_HAND)
    cat = Catalog([catalog])
    sizes = {n: s for n, s, *_ in OBJECTS}
    found: list[dict[str, Any]] = []
    for name in names:
        obj = cat.load(name)
        tried = starts = 0
        t0 = time.perf_counter()
        held: dict[tuple, dict[float, bool]] = {}
        for tid, left, distal, dl, dr, z, goals in candidates(name, sizes[name], grid):
            start = StartGrasp(left, _FACES[left], tuple(float(x) for x in distal), dl, dr, z)

            def problem(
                hand: Any, start: StartGrasp = start, goals: tuple = goals, obj: Any = obj
            ) -> Any:
                return build_problem(obj, Task(obj.name, "search", start, goals), hand, context=ctx)

            key = (left, distal, dl, dr, z)
            if key not in held:
                starts += 1
                held[key] = {}
                for w, h in [*fixed.items(), (0.0, act)]:
                    try:
                        problem(h).check_start()
                        held[key][w] = True
                    except VftwinError:
                        held[key][w] = False
            ok = held[key]
            if not ok[0.0]:
                continue  # the actuated palm starts at 60 mm: its start is the 60 mm palm's
            tried += 1
            solved_at = None
            for w in WIDTHS:
                if ok[w] and solve(problem(fixed[w]), time_limit=time_limit).status == "solved":
                    solved_at = w
                    break
            if solved_at is not None:
                continue
            r = solve(problem(act), time_limit=time_limit)
            if r.status != "solved":
                continue
            palms = [round(s.palm, 4) for s in r.states]
            row = {
                "object": name,
                "task": tid,
                "left_face": left,
                "distal": list(distal),
                "d_left": dl,
                "d_right": dr,
                "z": z,
                "goals": list(goals),
                "cost": r.cost,
                "steps": len(r.actions),
                "actions": list(r.actions),
                "palm_widths": sorted(set(palms)),
                "fixed_palms_holding_start": [w for w in WIDTHS if ok[w]],
            }
            if twin:
                row["twin"] = twin_check(catalog, row, f"found{len(found) + 1}")
            found.append(row)
            emit(json.dumps(row))
        emit(
            json.dumps(
                {
                    "object": name,
                    "summary": True,
                    "starts": starts,
                    "tasks_tried": tried,
                    "found": sum(f["object"] == name for f in found),
                    "time_s": round(time.perf_counter() - t0, 1),
                }
            )
        )
    return found


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("catalog", type=Path)
    ap.add_argument(
        "--search",
        action="store_true",
        help="search tasks only the actuated palm does (after authoring)",
    )
    ap.add_argument(
        "--object",
        action="append",
        default=None,
        help="object to search (repeatable; default: the tall ones)",
    )
    ap.add_argument("--time-limit", type=float, default=20.0, help="per plan, s")
    ap.add_argument("--grid", type=float, default=0.02, help="d grid of the starts, m")
    ap.add_argument("--out", type=Path, default=None, help="also write the JSON lines here")
    ap.add_argument(
        "--twin",
        action="store_true",
        help="author each task found (OBJECT/foundN) and run its plan once in the nominal twin",
    )
    a = ap.parse_args(argv)
    ids = author(a.catalog)
    if not a.search:
        print("\n".join(ids))
        return 0
    fh = a.out.open("a") if a.out else None

    def emit(line: str) -> None:
        print(line, flush=True)
        if fh:
            fh.write(line + "\n")
            fh.flush()

    search(a.catalog, a.object or sorted(TALL), a.time_limit, a.grid, emit, a.twin)
    return 0


if __name__ == "__main__":
    sys.exit(main())
