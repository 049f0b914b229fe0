"""`objects list`, `objects show`, `tasks list`."""

from __future__ import annotations

from typing import Annotated, Any

import typer
from rich.table import Table

from vftwin.cli.app import (
    CatalogOpt,
    JsonOpt,
    catalog,
    emit_json,
    objects_app,
    stderr,
    stdout,
    tasks_app,
)
from vftwin.model.objects import ObjectModel


def _summary(obj: ObjectModel) -> dict[str, Any]:
    return {
        "name": obj.name,
        "shape": obj.shape.get("kind", "mesh"),
        "faces": len(obj.faces),
        "regions": len(obj.regions),
        "tasks": len(obj.tasks),
        "mass_kg": obj.mass,
        "folder": str(obj.folder) if obj.folder else None,
    }


def describe(obj: ObjectModel) -> dict[str, Any]:
    try:
        from vftwin.authoring.describe import describe_object
    except ImportError:
        describe_object = None
    if describe_object is not None:
        return describe_object(obj)
    return {
        **_summary(obj),
        "faces": [
            {
                "id": f.id,
                "normal": f.normal.tolist(),
                "vertices": f.vertices.tolist(),
                "frame": {
                    "origin": f.centroid.tolist(),
                    "u": f.u_axis.tolist(),
                    "v": f.v_axis.tolist(),
                },
                "polygon": [list(p) for p in f.polygon.exterior.coords[:-1]],
            }
            for f in obj.faces.values()
        ],
        "parallel_pairs": [list(p) for p in obj.parallel_pairs()],
        "regions": {
            r.name: {"face": r.face, "polygon": [list(p) for p in r.polygon.exterior.coords[:-1]]}
            for r in obj.regions.values()
        },
        "tasks": sorted(obj.tasks),
    }


@objects_app.command("list")
def objects_list(catalog_dirs: CatalogOpt = None, as_json: JsonOpt = False) -> None:
    """List the objects on the catalog search path: --catalog folders, VFTWIN_CATALOG, your
    own objects (the per-user data folder, where `objects new` writes), the shipped ones."""
    cat = catalog(catalog_dirs)
    good, broken = cat.scan()
    rows = [_summary(o) for o in good]
    for name, err in broken:  # a corrupt entry is named, and hides none of the good ones
        stderr.print(f"warning: object {name} is broken: {err}", markup=False, soft_wrap=True)
    if as_json:
        emit_json({"objects": rows, "catalog_path": [str(d) for d in cat.dirs],
                   "broken": [{"name": n, "error": e} for n, e in broken],
                   "new_objects_go_to": str(cat.user_dir)})
        return
    t = Table(title="objects")
    for c in ("name", "shape", "faces", "regions", "tasks", "mass_kg", "folder"):
        t.add_column(c, overflow="fold")
    for r in rows:
        t.add_row(
            *(
                str(r[c])
                for c in ("name", "shape", "faces", "regions", "tasks", "mass_kg", "folder")
            )
        )
    stdout.print(t)
    stdout.print(f"catalog search path: {', '.join(str(d) for d in cat.dirs)}", markup=False,
                 soft_wrap=True)
    stdout.print(f"`vftwin objects new` writes into {cat.user_dir}", markup=False,
                 soft_wrap=True)


@objects_app.command("show")
def objects_show(
    name: Annotated[str, typer.Argument(help="Object name")],
    catalog_dirs: CatalogOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Show an object's faces (with their 2-D frames), regions and tasks."""
    obj = catalog(catalog_dirs).load(name)
    if as_json:
        emit_json(describe(obj))
        return
    # markup off, no wrapping: the time to print stays linear in the description's length
    stdout.print(f"{obj.name}  {obj.description}", markup=False, soft_wrap=True)
    stdout.print(
        f"shape {obj.shape}  mass {obj.mass} kg  friction {obj.friction}  volume "
        f"{obj.volume:.4g} m^3"
    )
    stdout.print("faces (frame: origin at the centroid, u along the first edge, v = n x u; "
                 "regions are written in it)", markup=False, soft_wrap=True)
    t = Table()
    for c in ("id", "normal", "u axis", "area m^2", "neighbours", "opposite"):
        t.add_column(c)
    for f in obj.faces.values():
        t.add_row(
            f.id,
            "[" + ", ".join(f"{x:+.3f}" for x in f.normal) + "]",
            "[" + ", ".join(f"{x:+.3f}" for x in f.u_axis) + "]",
            f"{f.area:.4g}",
            " ".join(sorted(obj.adjacency[f.id])),
            str(obj.opposite_face(f.id) or "-"),
        )
    stdout.print(t)
    if obj.regions:
        t = Table(title="regions (face frame, m; as --polygon takes them)")
        t.add_column("name")
        t.add_column("face")
        t.add_column("polygon")
        for r in obj.regions.values():
            pts = " ".join(f"{x:.6g},{y:.6g}" for x, y in r.polygon.exterior.coords[:-1])
            t.add_row(r.name, r.face, pts)
        stdout.print(t)
    stdout.print("tasks: " + (", ".join(t.id for t in obj.tasks.values()) or "none"))


@tasks_app.command("list")
def tasks_list(
    object_name: Annotated[str | None, typer.Argument(help="Only this object's tasks")] = None,
    catalog_dirs: CatalogOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """List tasks (start grasp and goal regions)."""
    cat = catalog(catalog_dirs)
    rows = []
    if object_name is None:
        good, broken = cat.scan()
        for name, err in broken:
            stderr.print(f"warning: object {name} is broken: {err}", markup=False, soft_wrap=True)
        found = [t for o in good for t in o.tasks.values()]
    else:
        obj = cat.load(object_name)
        found = list(obj.tasks.values())
    for task in found:
        tid = task.id
        st = task.start
        ref = task.reference or {}
        rows.append(
            {
                "id": tid,
                "start": {
                    "left_face": st.left_face,
                    "right_face": st.right_face,
                    "distal": list(st.distal),
                    "d_left": st.d_left,
                    "d_right": st.d_right,
                    "z": st.z,
                },
                "goals": list(task.goals),
                "reference": {"status": ref.get("status"), "cost": ref.get("cost")}
                if ref
                else None,
            }
        )
    if as_json:
        emit_json({"tasks": rows})
        return
    t = Table(title="tasks")
    for c in ("id", "start (faces, distal, d_left m, d_right m, z m)", "goals", "reference"):
        t.add_column(c)
    for r in rows:
        s = r["start"]
        ref = r["reference"] or {}
        faces = f"{s['left_face']}/{s['right_face']}"
        t.add_row(
            r["id"],
            f"{faces} {s['distal']} {s['d_left']} {s['d_right']} {s['z']}",
            " ".join(r["goals"]),
            f"{ref.get('status', '-')} {ref.get('cost') or ''}",
        )
    stdout.print(t)
