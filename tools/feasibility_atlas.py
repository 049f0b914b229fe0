"""Per-primitive feasibility atlas: for each object, lattice states sampled per primitive
family (both ones the planner's model calls feasible and ones it refuses), the grasp
established by physics in the twin, the one primitive executed, and the model's verdict set
against the twin's outcome (success, or drop / slid_out / no_roll / joint_limit /
off_target), with the landing errors of the successes.

    python tools/feasibility_atlas.py OBJECT|FOLDER ... [--catalog DIR] [--hand reference]
        [--model physics|reference] [--budget 8] [--seed 0] [--family rotate ...]
        [--params pad_mu_high=1.6 ...] [--workers 1] [--json] [--out FILE.json]

    python tools/feasibility_atlas.py --random N --seed S [--classes box ...]
        [--tasks-per-object 2] [--write DIR] [--budget 3] ...

    python tools/feasibility_atlas.py --summarise A.json B.json ...

`--summarise` pools atlas documents that `--out` wrote (e.g. one `--random` run per seed):
the per class and family table over all their objects, each named SEED:NAME.
OBJECT is a catalog name, FOLDER an object's folder (one with object.json); no target: the
six shipped objects. `--random N` draws N objects instead, from the random-object generator
of tools/bench_planner.py (vftwin/planner/bench_objects.py: boxes, regular and irregular
prisms, rounded prisms, scanned hulls; `--classes` also truncated_triangle), with random
tasks (their starts seed the atlas's walks), writes them to --write DIR (a catalog folder)
when given, and reports agreement per object class and primitive family as well (also
when the targets are all such objects, e.g. `--catalog DIR` and the names it wrote: the same
objects again under another model or code).
Prints a table per object and family (or, with --json, one JSON object on stdout);
progress goes to stderr. Exit 2 on bad input, 4 when a plugin fails.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.errors import InputError, exit_code  # noqa: E402


def parse_params(items: list[str]) -> dict[str, Any]:
    """`name=value` pairs; a value is JSON (numbers, lists, true/false) or a plain string."""
    out: dict[str, Any] = {}
    for it in items:
        name, sep, val = it.partition("=")
        if not sep or not name:
            raise InputError(f"--params {it!r}: expected NAME=VALUE (pad_mu_high=1.6)")
        try:
            out[name.strip()] = json.loads(val)
        except json.JSONDecodeError:  # a word: a string value (pad_model=friction)
            if not val.strip() or not val.strip().replace("-", "").replace("_", "").isalnum():
                raise InputError(f"--params {it!r}: the value is not a number, list, "
                                 "true/false or a word") from None
            out[name.strip()] = val.strip()
    return out


def load_objects(targets: list[str], catalog_dirs: list[str]) -> list[Any]:
    from vftwin.model.catalog import Catalog, shipped_catalog
    from vftwin.model.objects import load_object_file

    cat = Catalog(catalog_dirs)
    if not targets:
        targets = sorted(p.parent.name for p in shipped_catalog().glob("*/object.json"))
    out = []
    for t in targets:
        p = Path(t)
        if p.is_dir() or p.name == "object.json":
            f = p / "object.json" if p.is_dir() else p
            if not f.is_file():
                raise InputError(f"no object.json in folder {p}")
            out.append(load_object_file(f))
        else:
            out.append(cat.load(t))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("targets", nargs="*", help="object names or object folders")
    ap.add_argument("--catalog", action="append", default=[], metavar="DIR",
                    help="extra catalog folder (repeatable)")
    ap.add_argument("--hand", default="reference", help="hand name or hand file")
    ap.add_argument("--model", default=None,
                    help="planner model whose verdicts are checked (default: physics)")
    ap.add_argument("--arm", default="panda")
    ap.add_argument("--budget", type=int, default=8, help="samples per primitive family")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--family", action="append", default=[],
                    help="only these primitive families (repeatable)")
    ap.add_argument("--params", action="append", default=[], metavar="NAME=VALUE",
                    help="twin parameter override (repeatable), e.g. pad_mu_high=1.6")
    ap.add_argument("--resolution", type=float, default=0.005, help="lattice step, m")
    ap.add_argument("--tol-d-mm", type=float, default=5.0)
    ap.add_argument("--tol-z-mm", type=float, default=5.0)
    ap.add_argument("--tol-deg", type=float, default=10.0)
    ap.add_argument("--random", type=int, metavar="N", help="N random objects instead")
    ap.add_argument("--classes", nargs="*", metavar="CLASS",
                    help="--random: draw these object classes in turn (default: box "
                    "regular_prism irregular_prism rounded_prism scanned; also "
                    "truncated_triangle)")
    ap.add_argument("--tasks-per-object", type=int, default=2,
                    help="--random: random tasks per object")
    ap.add_argument("--write", type=Path, metavar="DIR",
                    help="--random: also write the objects (with their tasks) to this "
                    "catalog folder")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    ap.add_argument("--out", type=Path, help="also write the JSON document here")
    ap.add_argument("--summarise", nargs="+", type=Path, metavar="ATLAS.json",
                    help="pool these atlas documents (per class and family) instead of running")
    a = ap.parse_args(argv)
    return exit_code("feasibility_atlas", lambda: summarise_files(a) if a.summarise else run(a))


def run(a: argparse.Namespace) -> int:
    from vftwin.atlas.classify import Tolerances
    from vftwin.atlas.run import atlas
    from vftwin.atlas.summary import table
    from vftwin.model.hand import load_hand
    from vftwin.storage import atomic_write_json
    from vftwin.twin.arms import check_arm
    from vftwin.twin.params import TwinParams

    if a.budget < 1:
        raise InputError(f"--budget must be >= 1, got {a.budget}")
    if a.workers < 1:
        raise InputError(f"--workers must be >= 1, got {a.workers}")
    check_arm(a.arm, "--arm")
    if min(a.tol_d_mm, a.tol_z_mm, a.tol_deg) <= 0:
        raise InputError("--tol-d-mm, --tol-z-mm and --tol-deg must be > 0")
    from vftwin.plugins import registry

    known = sorted({p.family for p in registry().all("primitive")})
    bad = sorted(set(a.family) - set(known))
    if bad:
        raise InputError(f"--family {', '.join(bad)}: no such primitive family "
                         f"(known: {', '.join(known)})")
    from vftwin.model.rules import DEFAULT_MODEL, load_model

    model = load_model(a.model or DEFAULT_MODEL).name  # an unknown name fails here
    params = parse_params(a.params)
    hand = load_hand(a.hand)
    TwinParams.from_dict(a.seed, hand.spec, params)  # unknown or bad names fail before any run
    classes: dict[str, str] = {}
    if a.random is not None:
        objects, classes = random_objects(a, hand)
    else:
        objects = load_objects(a.targets, a.catalog)
        classes = random_classes([o.name for o in objects])
    t0 = time.perf_counter()

    def progress(msg: str) -> None:
        print(f"[atlas {time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)

    doc = atlas(objects, hand, budget=a.budget, seed=a.seed, arm=a.arm, params=params or None,
                resolution=a.resolution, families=a.family or None, workers=a.workers,
                tol=Tolerances(a.tol_d_mm, a.tol_z_mm, a.tol_deg), progress=progress,
                model=model)
    if classes:
        from vftwin.atlas.summary import by_class

        doc["random"] = {"n": a.random, "seed": a.seed, "tasks_per_object": a.tasks_per_object,
                         "classes": classes, "drawn": a.random is not None}
        doc["by_class"] = by_class(doc, classes)
    if a.out:
        atomic_write_json(a.out, doc)
    if a.json:
        print(json.dumps(doc))
    else:
        print(table(doc))
        if classes:
            from vftwin.atlas.summary import class_table

            print()
            print(class_table(doc["by_class"]))
    return 0


def summarise_files(a: argparse.Namespace) -> int:
    """The per class and family summary of several atlas documents pooled (objects named
    SEED:NAME, classes from each document's `random` record or its names)."""
    from vftwin.atlas.summary import by_class, class_table

    if a.targets or a.random is not None:
        raise InputError("--summarise reads atlas files: give no objects and no --random")
    objects: dict[str, Any] = {}
    classes: dict[str, str] = {}
    runs = []
    for f in a.summarise:
        try:
            doc = json.loads(f.read_text())
        except (OSError, json.JSONDecodeError) as e:
            raise InputError(f"--summarise {f}: not an atlas JSON file ({e})") from None
        if not isinstance(doc, dict) or doc.get("schema") != "vftwin-atlas/1":
            raise InputError(f"--summarise {f}: not an atlas document (schema vftwin-atlas/1)")
        cls = (doc.get("random") or {}).get("classes") or random_classes(list(doc["objects"]))
        for name, rec in doc["objects"].items():
            key = f"{doc.get('seed')}:{name}"
            if key in objects:
                raise InputError(f"--summarise: object {key} is in two files")
            objects[key] = rec
            classes[key] = cls.get(name, "other")
        runs.append({"file": str(f), "seed": doc.get("seed"), "objects": len(doc["objects"]),
                     "budget_per_family": doc.get("budget_per_family")})
    summary = by_class({"objects": objects}, classes)
    out = {"runs": runs, "objects": len(objects),
           "classes": sorted(set(classes.values())), "by_class": summary}
    if a.out:
        from vftwin.storage import atomic_write_json

        atomic_write_json(a.out, out)
    if a.json:
        print(json.dumps(out))
        return 0
    for r in runs:
        print(f"{r['file']}: seed {r['seed']}, {r['objects']} objects, budget "
              f"{r['budget_per_family']}")
    print(f"{len(objects)} objects, {len(out['classes'])} classes")
    print(class_table(summary))
    return 0


def random_classes(names: list[str]) -> dict[str, str]:
    """Each object's class when every name is a --random object's (r000_box, as --write
    wrote them: the same set again, e.g. under another model), else {}."""
    import re

    from vftwin.planner import bench_objects as bo

    known = (*bo.FAMILIES, *bo.EXTRA_FAMILIES)
    out = {}
    for n in names:
        m = re.fullmatch(r"r\d{3}_(\w+)", n)
        if m is None or m.group(1) not in known:
            return {}
        out[n] = m.group(1)
    return out


def random_objects(a: argparse.Namespace, hand: Any) -> tuple[list[Any], dict[str, str]]:
    """The --random objects (with their tasks) and each one's class; written to --write."""
    import numpy as np

    from vftwin.model.objects import load_object_file, object_from_spec
    from vftwin.planner import bench_objects as bo
    from vftwin.storage import atomic_write_text

    if a.targets:
        raise InputError("give objects or --random N, not both")
    if a.random < 1 or a.tasks_per_object < 1:
        raise InputError("--random and --tasks-per-object must be >= 1")
    known = (*bo.FAMILIES, *bo.EXTRA_FAMILIES)
    bad = sorted(set(a.classes or ()) - set(known))
    if bad:
        raise InputError(f"--classes {', '.join(bad)}: no such object class "
                         f"(known: {', '.join(known)})")
    if a.write is not None:
        taken = [p.name for p in a.write.glob("r[0-9][0-9][0-9]_*") if p.is_dir()]
        if taken:
            raise InputError(f"--write {a.write}: random object folder(s) exist already: "
                             f"{', '.join(sorted(taken))}")

    def log(msg: str) -> None:
        print(f"[atlas] {msg}", file=sys.stderr, flush=True)

    specs = bo.random_specs(a.random, [a.tasks_per_object] * a.random,
                            np.random.default_rng(a.seed), hand, a.classes or None, log)
    objects, classes = [], {}
    for cls, spec in specs:
        if not spec.get("tasks"):
            log(f"{spec.get('name')}: no task after 20 draws; left out")
            continue
        if a.write is not None:
            folder = a.write / spec["name"]
            folder.mkdir(parents=True)
            atomic_write_text(folder / "object.json", json.dumps(spec, indent=1) + "\n")
            obj = load_object_file(folder / "object.json")
        else:
            obj = object_from_spec(json.loads(json.dumps(spec)))
        objects.append(obj)
        classes[obj.name] = cls
    return objects, classes


if __name__ == "__main__":
    sys.exit(main())
