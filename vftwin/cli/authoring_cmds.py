"""Authoring commands: `objects new|render`, `regions add|list|remove`, `tasks add`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vftwin.cli.app import (
    CatalogOpt,
    JsonOpt,
    catalog,
    emit_json,
    objects_app,
    regions_app,
    tasks_app,
)
from vftwin.cli.app import stdout as out
from vftwin.errors import InputError


def say(text: str) -> None:
    out.print(text, markup=False, soft_wrap=True)


ForceOpt = Annotated[bool, typer.Option("--force", help="Replace an existing entry of that name.")]


def _folder(cat, name: str) -> Path:  # noqa: ANN001
    obj = cat.load(name)
    assert obj.folder is not None
    return obj.folder


@objects_app.command("new")
def objects_new(
    name: Annotated[str, typer.Argument(help="Object name: lower-case letters, digits, _.")],
    box: Annotated[
        tuple[float, float, float] | None,
        typer.Option("--box", metavar="W D H", help="A box spanning W x D x H m along x, y, z."),
    ] = None,
    prism: Annotated[
        str | None,
        typer.Option(
            "--prism",
            metavar="'x1,y1 x2,y2 ...'",
            help="Convex cross-section (m), extruded along +z by --height.",
        ),
    ] = None,
    regular_prism: Annotated[
        int | None,
        typer.Option(
            "--regular-prism", metavar="N", help="Regular N-gon prism (--side, --height)."
        ),
    ] = None,
    side: Annotated[
        float | None, typer.Option("--side", help="Regular prism side length, m.")
    ] = None,
    height: Annotated[
        float | None, typer.Option("--height", help="Prism height along z, m.")
    ] = None,
    from_mesh: Annotated[
        Path | None,
        typer.Option(
            "--from-mesh",
            metavar="FILE",
            help="OBJ, STL or PLY mesh or point cloud: its convex hull.",
        ),
    ] = None,
    round_edges: Annotated[
        float | None,
        typer.Option(
            "--round-edges",
            metavar="R",
            help="Round the long (z) edges with radius R m; flat parts stay the faces.",
        ),
    ] = None,
    mass: Annotated[float | None, typer.Option("--mass", help="Mass, kg.")] = None,
    density: Annotated[
        float | None, typer.Option("--density", help="Density, kg/m^3, when --mass is not given "
                                   "[default: 1000].")
    ] = None,
    friction: Annotated[float, typer.Option("--friction", help="Object lateral friction.")] = 1.0,
    description: Annotated[str, typer.Option("--description", help="Free text.")] = "",
    scale: Annotated[
        float, typer.Option("--scale", help="--from-mesh: factor to metres (0.001 for mm).")
    ] = 1.0,
    merge_tolerance: Annotated[
        float, typer.Option("--merge-tolerance", help="--from-mesh: coplanarity tolerance, m.")
    ] = 0.001,
    min_face_area: Annotated[
        float,
        typer.Option("--min-face-area", help="--from-mesh: smallest face, fraction of the area."),
    ] = 0.01,
    force: ForceOpt = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Create a catalog object: faces, convex mesh, mass properties and a preview picture.

    It goes into the first --catalog folder (or VFTWIN_CATALOG's), else into your own
    catalog in the per-user data folder (`vftwin objects list` shows where), never into
    the shipped catalog. A shipped object's name is refused.
    """
    from vftwin.authoring import build
    from vftwin.authoring.describe import describe_object
    from vftwin.authoring.store import write_new_object
    from vftwin.model.objects import load_object_file

    kinds = [
        k
        for k, v in (
            ("--box", box),
            ("--prism", prism),
            ("--regular-prism", regular_prism),
            ("--from-mesh", from_mesh),
        )
        if v is not None
    ]
    if len(kinds) != 1:
        raise InputError(
            "give exactly one of --box, --prism, --regular-prism, --from-mesh"
            + (f" (got {', '.join(kinds)})" if kinds else "")
        )
    cat = catalog(catalog_dirs, must_exist=False)  # a new --catalog folder is created
    existing = cat.locate(name)
    if existing is not None and cat.is_shipped(existing.parent):
        raise InputError(
            f"{name} already exists as a shipped object ({existing.parent}); a new object of "
            "that name would hide it and its tasks, even with --force: choose another name"
        )
    if existing is not None and not force:
        raise InputError(
            f"object {name} already exists in {existing.parent.parent}; pass --force to replace it"
        )
    if existing is not None and existing.parent.parent.resolve() != cat.user_dir.resolve():
        from vftwin.cli.app import stderr

        stderr.print(f"note: the new {name} in {cat.user_dir} will hide the one in "
                     f"{existing.parent.parent} (searched later)", markup=False,
                     soft_wrap=True)
    if (height is not None) and (box is not None or from_mesh is not None):
        raise InputError("--height goes with --prism and --regular-prism")
    if box is not None:
        shape = build.box_shape(*box, round_edges)
    elif from_mesh is not None:
        if round_edges is not None:
            raise InputError("--round-edges goes with --box, --prism and --regular-prism")
        shape = build.mesh_shape(from_mesh, scale, merge_tolerance, min_face_area)
    else:
        if height is None:
            raise InputError(f"{kinds[0]} needs --height H")
        if prism is not None:
            shape = build.cross_section_shape(prism, height, round_edges)
        else:
            if side is None:
                raise InputError("--regular-prism needs --side S")
            shape = build.regular_prism_shape(regular_prism or 0, side, height, round_edges)
    authored = build.author(
        name, shape, mass=mass, density=density, friction=friction, description=description
    )
    folder = write_new_object(cat.user_dir, authored, replace=force)
    model = load_object_file(folder / "object.json")
    if json_out:
        emit_json({"created": str(folder), **describe_object(model)})
        return
    pairs = ", ".join(f"{a}-{b}" for a, b in model.parallel_pairs())
    say(
        f"created {name} in {folder}: {len(model.faces)} faces, grasp pairs {pairs}, "
        f"mass {model.mass * 1e3:.1f} g; mesh.obj, preview.png"
    )


@objects_app.command("render")
def objects_render(
    name: Annotated[str, typer.Argument(help="Object name.")],
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="PNG or JPEG file, by its suffix "
                                  "(.png, .jpg, .jpeg) [default: ./NAME.png].")
    ] = None,
    task: Annotated[
        str | None, typer.Option("--task", help="Show only this task's start and goals.")
    ] = None,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """A picture of the object: faces numbered, start contacts red, goal regions blue."""
    from vftwin.authoring.render import render_png
    from vftwin.authoring.store import object_mesh
    from vftwin.storage import atomic_write_bytes

    target = output or Path(f"{name}.png")
    fmt = IMAGE_FORMATS.get(target.suffix.lower())
    if fmt is None:
        raise InputError(f"-o {target}: the picture is written as PNG (.png) or JPEG (.jpg, "
                         f".jpeg), not {target.suffix or 'a file without a suffix'!r}")
    obj = catalog(catalog_dirs).load(name)
    data = render_png(obj, object_mesh(obj), task)
    if fmt == "JPEG":
        data = _as_jpeg(data)
    atomic_write_bytes(target, data)
    if json_out:
        emit_json({"object": obj.name, "task": task, "file": str(target), "format": fmt})
        return
    say(f"wrote {target}")


IMAGE_FORMATS = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG"}


def _as_jpeg(png: bytes) -> bytes:
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.open(io.BytesIO(png)).convert("RGB").save(buf, format="JPEG", quality=92)
    return buf.getvalue()


@regions_app.command("add")
def regions_add(
    obj_name: Annotated[str, typer.Argument(metavar="OBJECT", help="Object name.")],
    name: Annotated[str, typer.Argument(help="Region name.")],
    face: Annotated[str, typer.Option("--face", help="Face id the region lies on.")],
    rect: Annotated[
        tuple[float, float, float, float] | None,
        typer.Option("--rect", metavar="U0 V0 U1 V1", help="Rectangle in the face frame, m."),
    ] = None,
    polygon: Annotated[
        str | None,
        typer.Option("--polygon", metavar="'u,v ...'", help="Convex polygon in the face frame, m."),
    ] = None,
    force: ForceOpt = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Add a named convex region on a face (face frame: see `objects show NAME --json`).

    A task's goal is reached when both contact regions lie in goal regions: docs/model.md.
    """
    from vftwin.authoring.edit import add_region, region_points
    from vftwin.authoring.store import read_spec, save_edited

    cat = catalog(catalog_dirs)
    obj = cat.load(obj_name)
    folder = _folder(cat, obj_name)
    spec = add_region(obj, read_spec(folder), name, face, region_points(rect, polygon), force)
    model = save_edited(folder, spec)
    r = model.regions[name]
    if json_out:
        emit_json({"object": obj_name, "region": name, "face": face, "area_m2": r.polygon.area,
                   "polygon": [list(p) for p in r.polygon.exterior.coords[:-1]]})
        return
    say(f"region {name} on face {face} of {obj_name}: {r.polygon.area:.6g} m² "
        f"({r.polygon.area * 1e6:.1f} mm²)")


@regions_app.command("list")
def regions_list(
    obj_name: Annotated[str, typer.Argument(metavar="OBJECT", help="Object name.")],
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """The object's regions: face, area, polygon and the tasks that use them."""
    obj = catalog(catalog_dirs).load(obj_name)
    rows = []
    for r in obj.regions.values():
        rows.append(
            {
                "name": r.name,
                "face": r.face,
                "area": float(round(r.polygon.area, 12)),  # m²
                "polygon": [
                    [float(round(u, 9)), float(round(v, 9))]
                    for u, v in r.polygon.exterior.coords[:-1]
                ],
                "goal_of": [t.name for t in obj.tasks.values() if r.name in t.goals],
            }
        )
    if json_out:
        emit_json({"object": obj.name, "regions": rows})
        return
    if not rows:
        say(f"{obj.name} has no regions")
    for row in rows:
        tasks = ", ".join(row["goal_of"]) or "-"
        pts = " ".join(f"{u:.6g},{v:.6g}" for u, v in row["polygon"])
        say(
            f"{row['name']:<20} face {row['face']:<4} {row['area']:.4g} m²  "
            f"polygon (face frame, m) '{pts}'  goal of: {tasks}"
        )


@regions_app.command("remove")
def regions_remove(
    obj_name: Annotated[str, typer.Argument(metavar="OBJECT", help="Object name.")],
    name: Annotated[str, typer.Argument(help="Region name.")],
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Remove a region (not while a task uses it as a goal)."""
    from vftwin.authoring.edit import remove_region
    from vftwin.authoring.store import read_spec, save_edited

    cat = catalog(catalog_dirs)
    obj = cat.load(obj_name)
    folder = _folder(cat, obj_name)
    save_edited(folder, remove_region(obj, read_spec(folder), name))
    if json_out:
        emit_json({"object": obj_name, "removed": name})
        return
    say(f"removed region {name} from {obj_name}")


@tasks_app.command("add")
def tasks_add(
    obj_name: Annotated[str, typer.Argument(metavar="OBJECT", help="Object name.")],
    name: Annotated[str, typer.Argument(help="Task name (the id is OBJECT/NAME).")],
    left_face: Annotated[str, typer.Option("--left-face", help="Face the left pad touches.")],
    distal: Annotated[
        str, typer.Option("--distal", metavar="'x,y,z'", help="Palm-to-fingertip direction.")
    ],
    d_left: Annotated[float, typer.Option(
        "--d-left", help="Left finger: distance along the pad from the finger's joint to the "
        "object's proximal edge, m (docs/model.md).")],
    d_right: Annotated[float, typer.Option(
        "--d-right", help="Right finger: the same distance on the right, m (docs/model.md).")],
    goal: Annotated[
        list[str], typer.Option("--goal", metavar="REGION", help="Goal region (repeatable).")
    ],
    z: Annotated[
        float, typer.Option("--z", help="Pad centre above the centre of the left face, along the "
                            "hand normal, m (docs/model.md).")
    ] = 0.0,
    hand: Annotated[str, typer.Option("--hand", help="Hand for the feasibility check.")] = (
        "reference"
    ),
    force: ForceOpt = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Add a task: a start grasp and goal regions; infeasible start grasps are rejected.

    What d and z measure, and the limits a start grasp must keep: docs/model.md.
    """
    from vftwin.authoring.edit import add_task, make_start
    from vftwin.authoring.store import read_spec, save_edited

    cat = catalog(catalog_dirs)
    obj = cat.load(obj_name)
    folder = _folder(cat, obj_name)
    start = make_start(obj, left_face, distal, d_left, d_right, z)
    spec = add_task(obj, read_spec(folder), name, start, goal, hand, force)
    save_edited(folder, spec)
    if json_out:
        emit_json({"task": f"{obj_name}/{name}", "left_face": start.left_face,
                   "right_face": start.right_face, "d_left": d_left, "d_right": d_right, "z": z,
                   "goals": list(goal)})
        return
    say(
        f"task {obj_name}/{name}: fingers on faces {start.left_face} and "
        f"{start.right_face}, goals {', '.join(goal)}"
    )
