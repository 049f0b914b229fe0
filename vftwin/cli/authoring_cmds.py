"""Authoring commands: `objects new|render`, `regions add|list|remove|grid`,
`tasks add|suggest|import`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from vftwin.authoring.regions3d import POINTS3D_TOL
from vftwin.authoring.scan_regions import COLOR_TOL, SCAN_TOL
from vftwin.cli.app import (
    CatalogOpt,
    JsonOpt,
    catalog,
    emit_json,
    objects_app,
    output_file,
    regions_app,
    tasks_app,
)
from vftwin.cli.app import stdout as out
from vftwin.errors import InputError


def say(text: str) -> None:
    out.print(text, markup=False, soft_wrap=True)


ForceOpt = Annotated[bool, typer.Option("--force", help="Replace an existing entry of that name.")]


def save_edited_checked(folder: Path, spec: dict[str, Any], name: str, face: str) -> Any:
    """save_edited, after the typed region is checked against the planner's minimum contact."""
    import json

    from vftwin.authoring.regions3d import min_goal_area
    from vftwin.authoring.store import save_edited
    from vftwin.model.objects import object_from_spec
    from vftwin.units import check_min_area

    model = object_from_spec(json.loads(json.dumps(spec)), folder)
    check_min_area(model.regions[name].polygon.area, min_goal_area(),
                   f"region {name} on face {face}")
    return save_edited(folder, spec)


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
    friction: Annotated[float | None, typer.Option(
        "--friction", help="Object lateral friction [default: 1.0; with --force: the old "
        "object's].")] = None,
    description: Annotated[str | None, typer.Option(
        "--description", help="Free text [with --force: the old object's].")] = None,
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
    force: Annotated[bool, typer.Option(
        "--force", help="Replace an existing object's shape, keeping its regions and tasks "
        "that still fit the new one (refused if any would be lost: see --discard-tasks) and "
        "its density, friction and description unless given.")] = False,
    discard_tasks: Annotated[bool, typer.Option(
        "--discard-tasks", help="With --force: drop the regions and tasks that no longer fit "
        "the new shape instead of refusing.")] = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Create a catalog object: faces, convex mesh, mass properties and a preview picture.

    It goes into the first --catalog folder (or VFTWIN_CATALOG's), else into your own
    catalog in the per-user data folder (`vftwin objects list` shows where), never into
    the shipped catalog. A shipped object's name is refused. To change only the mass or the
    friction, use `vftwin objects edit`.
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
        from vftwin.authoring.store import already_exists, read_spec

        raise InputError(already_exists(name, existing.parent.parent, read_spec(existing.parent)))
    if discard_tasks and not force:
        raise InputError("--discard-tasks goes with --force")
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
    if existing is not None and existing.parent.parent.resolve() == cat.user_dir.resolve():
        # a new shape for the same object: what was not given again stays as it was
        from vftwin.authoring.store import read_spec

        old = read_spec(existing.parent)
        if friction is None:
            friction = float(old.get("friction", 1.0))
        if description is None:
            description = str(old.get("description", ""))
        if mass is None and density is None and old.get("mass") and old.get("volume"):
            density = float(old["mass"]) / float(old["volume"])
    authored = build.author(
        name, shape, mass=mass, density=density,
        friction=1.0 if friction is None else friction, description=description or "",
    )
    from vftwin.authoring.lifecycle import Carried, carry_over

    carried: list[Carried] = []

    def merge(old: dict[str, Any]) -> dict[str, Any]:
        c = carry_over(old, authored.spec)
        if c.loses and not discard_tasks:
            raise InputError(
                f"replacing {name}'s shape would lose {c.lost_text()}; nothing was changed: "
                "add --discard-tasks to replace it and drop them"
            )
        carried.append(c)
        return c.spec

    folder = write_new_object(cat.user_dir, authored, replace=force, merge=merge)
    model = load_object_file(folder / "object.json")
    kept = carried[0] if carried else None
    from vftwin.authoring.suggest import hold_report

    hold, hold_line, hold_warning = hold_report(model)
    if json_out:
        extra = {} if kept is None else {
            "kept_regions": kept.kept_regions, "kept_tasks": kept.kept_tasks,
            "discarded_regions": kept.lost_regions, "discarded_tasks": kept.lost_tasks}
        emit_json({"created": str(folder), **describe_object(model), **extra,
                   "holdable_pairs": hold, "hold_warning": hold_warning})
        return
    pairs = ", ".join(f"{a}-{b}" for a, b in model.parallel_pairs())
    say(
        f"{'replaced' if kept is not None else 'created'} {name} in {folder}: "
        f"{len(model.faces)} faces, grasp pairs {pairs}, "
        f"mass {model.mass * 1e3:.1f} g; mesh.obj, preview.png"
    )
    if kept is not None:
        say(f"kept {len(kept.kept_regions)} region(s) and {len(kept.kept_tasks)} task(s)"
            + (f"; discarded {kept.lost_text()}" if kept.loses else ""))
    say(hold_line)
    if hold_warning:
        from vftwin.cli.app import stderr

        stderr.print(hold_warning, markup=False, soft_wrap=True)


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
    names: Annotated[
        bool, typer.Option("--names/--no-names", help="Label each region with its name.")
    ] = True,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """A picture of the object: faces numbered, region names, start contacts, goal regions."""
    from vftwin.authoring.render import render_png
    from vftwin.authoring.store import object_mesh
    from vftwin.storage import atomic_write_bytes

    target = output or Path(f"{name}.png")
    fmt = IMAGE_FORMATS.get(target.suffix.lower())
    if fmt is None:
        raise InputError(f"-o {target}: the picture is written as PNG (.png) or JPEG (.jpg, "
                         f".jpeg), not {target.suffix or 'a file without a suffix'!r}")
    output_file(target, "-o", f"{name}.png")
    obj = catalog(catalog_dirs).load(name)
    data = render_png(obj, object_mesh(obj), task, region_names=names)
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
    face: Annotated[
        str | None, typer.Option("--face", help="Face id the region lies on (--rect, --polygon).")
    ] = None,
    rect: Annotated[
        tuple[float, float, float, float] | None,
        typer.Option("--rect", metavar="U0 V0 U1 V1", help="Rectangle in the face frame, m."),
    ] = None,
    polygon: Annotated[
        str | None,
        typer.Option("--polygon", metavar="'u,v ...'", help="Convex polygon in the face frame, m."),
    ] = None,
    points3d: Annotated[
        str | None,
        typer.Option(
            "--points3d",
            metavar="'x,y,z ...'",
            help="Points in the object frame, m: the region is their convex hull on the face "
            "they lie on.",
        ),
    ] = None,
    from_points: Annotated[
        Path | None,
        typer.Option(
            "--from-points",
            metavar="FILE.ply",
            help="A scan (point cloud) with the marked patch: one region per face it covers.",
        ),
    ] = None,
    color: Annotated[
        str | None,
        typer.Option("--color", metavar="R,G,B", help="--from-points: marking colour, 0-255."),
    ] = None,
    color_tolerance: Annotated[
        float,
        typer.Option("--color-tolerance", help="--from-points: RGB distance to --color, 0-255."),
    ] = COLOR_TOL,
    transform: Annotated[
        Path | None,
        typer.Option(
            "--transform",
            metavar="POSE.json",
            help="--from-points: the object's pose in the scan frame (vftwin-pose/1).",
        ),
    ] = None,
    register: Annotated[
        bool,
        typer.Option(
            "--register",
            help="--from-points: refine the pose by ICP of the whole scan to the object's faces.",
        ),
    ] = False,
    tolerance: Annotated[
        float | None,
        typer.Option(
            "--tolerance",
            help=f"How far a point may lie off its face, m (default {POINTS3D_TOL:g} for "
            f"--points3d, {SCAN_TOL:g} for --from-points).",
        ),
    ] = None,
    force: ForceOpt = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Add a named convex region on a face (face frame: see `objects show NAME --json`).

    A task's goal is reached when both contact regions lie in goal regions: docs/model.md.
    """
    from vftwin.authoring.edit import add_region, region_points
    from vftwin.authoring.store import edit_entry
    from vftwin.units import check_tolerance

    check_tolerance(tolerance, "--tolerance")
    cat = catalog(catalog_dirs)
    folder = _own_folder(cat, obj_name, "changed")  # the shipped catalog stays as shipped
    with edit_entry(folder) as (obj, spec):
        if points3d is not None or from_points is not None:
            lines, _report = _regions_add_3d(
                obj, spec, folder, name, face, rect, polygon, points3d, from_points, color,
                color_tolerance, transform, tolerance, force, register,
            )
            if json_out:
                emit_json(_report)
            else:
                for line in lines:
                    say(line)
            return
        if face is None:
            raise InputError(
                "give --face F with --rect or --polygon, or --points3d, or --from-points"
            )
        spec = add_region(obj, spec, name, face, region_points(rect, polygon), force)
        model = save_edited_checked(folder, spec, name, face)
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
    from vftwin.authoring.store import edit_entry, save_edited

    cat = catalog(catalog_dirs)
    folder = _own_folder(cat, obj_name, "changed")  # the shipped catalog stays as shipped
    with edit_entry(folder) as (obj, spec):
        save_edited(folder, remove_region(obj, spec, name))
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
        list[str] | None,
        typer.Option("--goal", metavar="REGION", help="Goal region (repeatable)."),
    ] = None,
    z: Annotated[
        float, typer.Option("--z", help="Pad centre above the centre of the left face, along the "
                            "hand normal, m (docs/model.md).")
    ] = 0.0,
    hand: Annotated[str, typer.Option("--hand", help="Hand for the feasibility check.")] = (
        "reference"
    ),
    goal_points3d: Annotated[
        list[str] | None,
        typer.Option(
            "--goal-points3d",
            metavar="'x,y,z ...'",
            help="A goal as object-frame points, m (repeatable): region TASK_goalK "
            "(K = 1, 2, ...) on the face they lie on.",
        ),
    ] = None,
    force: ForceOpt = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Add a task: a start grasp and goal regions; infeasible start grasps are rejected.

    What d and z measure, and the limits a start grasp must keep: docs/model.md.
    """
    from vftwin.authoring.edit import add_task, goal_pair_problem, make_start
    from vftwin.authoring.store import edit_entry, save_edited
    from vftwin.cli.app import stderr

    cat = catalog(catalog_dirs)
    folder = _own_folder(cat, obj_name, "changed")  # the shipped catalog stays as shipped
    goal = list(goal or [])
    with edit_entry(folder) as (obj, spec):
        start = make_start(obj, left_face, distal, d_left, d_right, z)
        if goal_points3d:
            obj, spec, made = _goal_regions_3d(obj, folder, spec, name, goal_points3d, force)
            goal += made
        spec = add_task(obj, spec, name, start, goal, hand, force)
        save_edited(folder, spec)
        unreachable = goal_pair_problem(obj, goal)
    if unreachable:
        stderr.print(f"warning: task {obj_name}/{name}: {unreachable}", markup=False,
                     soft_wrap=True)
    if json_out:
        emit_json({"task": f"{obj_name}/{name}", "left_face": start.left_face,
                   "right_face": start.right_face, "d_left": d_left, "d_right": d_right, "z": z,
                   "goals": list(goal)})
        return
    say(
        f"task {obj_name}/{name}: fingers on faces {start.left_face} and "
        f"{start.right_face}, goals {', '.join(goal)}"
    )


@tasks_app.command("suggest")
def tasks_suggest(
    obj_name: Annotated[str, typer.Argument(metavar="OBJECT", help="Object name.")],
    goal: Annotated[list[str], typer.Option("--goal", metavar="REGION",
                                            help="Goal region (repeatable).")],
    d: Annotated[list[float] | None, typer.Option(
        "--d", help="Candidate d for both fingers, m (repeatable) [default: 0.04, 0.07, 0.1].")
    ] = None,
    z: Annotated[list[float] | None, typer.Option(
        "--z", help="Candidate z, m (repeatable) [default: every 10 mm the pads may start at].")
    ] = None,
    time_limit: Annotated[float, typer.Option(
        "--time-limit", help="Planning time limit for each candidate, s.")] = 2.0,
    max_plans: Annotated[int, typer.Option(
        "--max-plans", help="Plan at most this many candidates.")] = 400,
    top: Annotated[int, typer.Option("--top", help="Show this many feasible starts.")] = 10,
    hand: Annotated[str, typer.Option("--hand", help="Hand to plan with.")] = "reference",
    add: Annotated[str | None, typer.Option(
        "--add", metavar="NAME", help="Add the cheapest start as task OBJECT/NAME.")] = None,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Start grasps from which a task with these goals is feasible, cheapest first, and why
    the other faces are ruled out (each candidate planned with a small time limit)."""
    from vftwin.cli.suggest_cmd import run_suggest

    run_suggest(catalog(catalog_dirs), obj_name, goal, d, z, time_limit, max_plans, top,
                hand, add, json_out)


def _scan_lines(fit: Any, from_points: Path, color: Any, color_tolerance: float, tol: float,
                named: list[tuple[str, Any]], model: Any) -> list[str]:
    """What `regions add --from-points` says: the scan's points, the registration, each region."""
    lines: list[str] = []
    split = len(named) > 1
    how = f"by colour {color} ± {color_tolerance:g}" if color is not None else "all points"
    stray = f", {fit.rejected_stray} on face(s) {', '.join(fit.stray_faces)} with too few" if (
        fit.rejected_stray
    ) else ""
    lines.append(
        f"scan {from_points}: {fit.total} points, {fit.selected} marked ({how}), {fit.used} used, "
        f"{fit.rejected} rejected ({fit.rejected_off_faces} off every face by more than "
        f"{tol * 1e3:.2f} mm{stray})"
    )
    if fit.registration is not None:
        r = fit.registration
        lines.append(
            f"registered: {r['fitness']:.0%} of the scan on the faces, inlier rms "
            f"{r['inlier_rms'] * 1e3:.3f} mm; pose corrected by {r['correction_mm']:.2f} mm, "
            f"{r['correction_deg']:.2f} deg"
        )
    for n, p in named:
        lines.append(
            f"region {n} on face {p.face}: {model.regions[n].polygon.area * 1e6:.1f} mm², "
            f"{p.points} points, distance to the face rms {p.rms_distance * 1e3:.3f} mm, "
            f"max {p.max_distance * 1e3:.3f} mm"
        )
    if split:
        lines.append(
            f"the patch spans faces {', '.join(p.face for _, p in named)}: one region per face, "
            f"named {', '.join(n for n, _ in named)}"
        )
    return lines


def _regions_add_3d(  # noqa: ANN001
    obj, spec: dict, folder: Path, name: str, face, rect, polygon, points3d, from_points, color,
    color_tolerance: float, transform, tolerance: float | None, force: bool,
    register: bool = False,
) -> tuple[list[str], dict]:
    """`regions add --points3d` and `--from-points`: regions placed from object-frame points.

    Called under the entry's lock with the spec read under it. Returns the lines to print and
    the same report as one JSON-ready mapping.
    """
    from vftwin.authoring.edit import add_generated_regions
    from vftwin.authoring.store import save_edited

    given = [k for k, v in (("--face", face), ("--rect", rect), ("--polygon", polygon)) if v]
    if given or (points3d is not None and from_points is not None):
        raise InputError(
            "give one of --face F --rect/--polygon, --points3d or --from-points"
            + (f" ({', '.join(given)}: not with the 3-D options)" if given else "")
        )
    if points3d is not None:
        from vftwin.authoring.regions3d import parse_points_3d, region_from_points3d

        if color is not None or transform is not None or register:
            raise InputError("--color, --transform and --register go with --from-points")
        fp = region_from_points3d(obj, parse_points_3d(points3d),
                                  POINTS3D_TOL if tolerance is None else tolerance)
        spec = add_generated_regions(
            obj, spec, [(name, fp.face, fp.polygon)], force, "--points3d"
        )
        model = save_edited(folder, spec)
        area = model.regions[name].polygon.area
        line = (
            f"region {name} on face {fp.face} of {obj.name}: {area * 1e6:.1f} mm², points up to "
            f"{fp.max_distance * 1e3:.3f} mm from the face"
        )
        report = {"object": obj.name, "regions": [
            {"name": name, "face": fp.face, "area": float(round(area, 12)),
             "max_distance": fp.max_distance}]}
        return [line], report
    from vftwin.authoring.scan_regions import fit_scan

    tol = SCAN_TOL if tolerance is None else tolerance
    fit = fit_scan(obj, from_points, color, color_tolerance, transform, tol, register)
    split = len(fit.patches) > 1
    named = [(f"{name}_f{p.face}" if split else name, p) for p in fit.patches]
    spec = add_generated_regions(
        obj, spec, [(n, p.face, p.polygon) for n, p in named], force,
        str(from_points),
    )
    model = save_edited(folder, spec)
    lines = _scan_lines(fit, from_points, color, color_tolerance, tol, named, model)
    report = {
        "object": obj.name,
        "scan": {"file": str(from_points), "points": fit.total, "marked": fit.selected,
                 "used": fit.used, "rejected_off_faces": fit.rejected_off_faces,
                 "rejected_stray": fit.rejected_stray, "stray_faces": fit.stray_faces,
                 "registration": fit.registration},
        "regions": [
            {"name": n, "face": p.face, "area": float(round(model.regions[n].polygon.area, 12)),
             "points": p.points, "rms_distance": p.rms_distance, "max_distance": p.max_distance}
            for n, p in named
        ],
    }
    return lines, report


@regions_app.command("grid")
def regions_grid(
    obj_name: Annotated[str, typer.Argument(metavar="OBJECT", help="Object name.")],
    face: Annotated[
        list[str] | None, typer.Option("--face", metavar="F", help="Face id (repeatable).")
    ] = None,
    all_faces: Annotated[bool, typer.Option("--all-faces", help="Every face.")] = False,
    rows: Annotated[int, typer.Option("--rows", help="Rows (row 1 at the highest v).")] = 1,
    cols: Annotated[int, typer.Option("--cols", help="Columns (column 1 at the lowest u).")] = 1,
    prefix: Annotated[
        str, typer.Option("--prefix", help="Name prefix: cells are PREFIXfFACE_rROWcCOL.")
    ] = "",
    force: ForceOpt = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Cut faces into rows x cols named cells (regions) covering them, e.g. for 'any top cell'."""
    from vftwin.authoring.edit import add_generated_regions
    from vftwin.authoring.grid import object_grid
    from vftwin.authoring.store import edit_entry, save_edited

    if bool(face) == all_faces:
        raise InputError("give --face F (repeatable) or --all-faces")
    cat = catalog(catalog_dirs)
    folder = _own_folder(cat, obj_name, "changed")  # the shipped catalog stays as shipped
    with edit_entry(folder) as (obj, spec):
        faces = list(obj.faces) if all_faces else list(dict.fromkeys(face or []))
        cells = object_grid(obj, faces, rows, cols, prefix)
        spec = add_generated_regions(
            obj, spec, [(c.name, c.face, c.polygon) for c in cells], force, "grid"
        )
        model = save_edited(folder, spec)
    if json_out:
        emit_json(
            {
                "object": obj_name,
                "rows": rows,
                "cols": cols,
                "regions": [
                    {
                        "name": c.name,
                        "face": c.face,
                        "row": c.row,
                        "col": c.col,
                        "area": float(round(model.regions[c.name].polygon.area, 12)),
                    }
                    for c in cells
                ],
            }
        )
        return
    for f in faces:
        mine = [c for c in cells if c.face == f]
        area = sum(model.regions[c.name].polygon.area for c in mine) / len(mine)
        say(
            f"face {f}: {rows} x {cols} cells {mine[0].name} .. {mine[-1].name}, "
            f"{area * 1e6:.1f} mm² each on average"
        )


@tasks_app.command("import")
def tasks_import(
    task_file: Annotated[
        Path, typer.Argument(help="Task set with object-frame goal polygons (paper_tasks.json).")
    ],
    only: Annotated[
        list[str] | None,
        typer.Option("--object", metavar="NAME", help="Import only this object (repeatable)."),
    ] = None,
    tolerance: Annotated[
        float, typer.Option("--tolerance", help="How far a goal point may lie off its face, m.")
    ] = POINTS3D_TOL,
    hand: Annotated[str, typer.Option("--hand", help="Hand for the feasibility check.")] = (
        "reference"
    ),
    force: ForceOpt = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Import a published task set: goal regions from object-frame polygons, tasks, references.

    The objects must be in the catalog; nothing is written unless every task imports.
    """
    from contextlib import ExitStack

    from vftwin.authoring.store import locked_entry, save_edited
    from vftwin.authoring.task_import import plan_import

    cat = catalog(catalog_dirs)
    imports = plan_import(cat, task_file, only, hand, tolerance, force)
    for imp in imports:  # the shipped catalog stays as shipped
        if imp.changed:
            _own_folder(cat, imp.name, "changed")
    with ExitStack() as locks:
        # every entry it writes locked (in one order: no deadlock), then planned again from
        # what is on disk under the locks, so a concurrent edit is neither lost nor overwritten
        for folder in sorted({imp.folder for imp in imports if imp.changed}):
            locks.enter_context(locked_entry(folder))
        imports = plan_import(catalog(catalog_dirs), task_file, only, hand, tolerance, force)
        for imp in imports:
            if imp.changed:
                save_edited(imp.folder, imp.spec)
    if json_out:
        emit_json(
            {
                "file": str(task_file),
                "objects": [
                    {
                        "name": i.name,
                        "folder": str(i.folder),
                        "regions_added": i.regions_added,
                        "regions_unchanged": i.regions_kept,
                        "tasks_added": i.tasks_added,
                        "tasks_unchanged": i.tasks_kept,
                    }
                    for i in imports
                ],
            }
        )
        return
    for i in imports:
        say(
            f"{i.name}: {len(i.regions_added)} region(s) added, {len(i.regions_kept)} unchanged; "
            f"{len(i.tasks_added)} task(s) added ({', '.join(i.tasks_added) or '-'}), "
            f"{len(i.tasks_kept)} unchanged"
        )


def _goal_regions_3d(  # noqa: ANN001
    obj, folder: Path, spec: dict, task: str, polygons: list[str], force: bool
) -> tuple:
    """`tasks add --goal-points3d`: (object with the regions, spec, their names)."""
    import copy

    from vftwin.authoring.edit import add_generated_regions
    from vftwin.authoring.regions3d import parse_points_3d, region_from_points3d
    from vftwin.model.objects import object_from_spec

    made = []
    for k, text in enumerate(polygons, 1):
        what = f"--goal-points3d #{k}"
        fp = region_from_points3d(obj, parse_points_3d(text, what), POINTS3D_TOL, what)
        made.append((f"{task}_goal{k}", fp.face, fp.polygon))
    spec = add_generated_regions(obj, spec, made, force, "--goal-points3d")
    return object_from_spec(copy.deepcopy(spec), folder), spec, [n for n, _, _ in made]


def _own_folder(cat: Any, name: str, verb: str) -> Path:
    """The folder of an object the user may change: not a shipped one."""
    folder = _folder(cat, name)
    if cat.is_shipped(folder):
        raise InputError(
            f"{name} is a shipped object ({folder}): it cannot be {verb}; create your own with "
            f"`vftwin objects new` under another name"
        )
    return folder


@objects_app.command("edit")
def objects_edit(
    name: Annotated[str, typer.Argument(help="Object name.")],
    mass: Annotated[float | None, typer.Option(
        "--mass", help="New mass, kg (the inertia scales with it; the shape stays).")] = None,
    friction: Annotated[float | None, typer.Option(
        "--friction", help="New object lateral friction.")] = None,
    description: Annotated[str | None, typer.Option(
        "--description", help="New free text.")] = None,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Change an object's mass, friction or description; its shape, regions and tasks stay.

    To change the shape, `vftwin objects new NAME ... --force` (it keeps what still fits).
    """
    from vftwin.authoring.store import edit_entry, save_edited
    from vftwin.units import check_friction, check_mass

    if mass is None and friction is None and description is None:
        raise InputError("give at least one of --mass KG, --friction MU, --description TEXT")
    check_mass(mass)
    check_friction(friction)
    cat = catalog(catalog_dirs)
    folder = _own_folder(cat, name, "edited")
    changed: dict[str, Any] = {}
    with edit_entry(folder) as (obj, spec):
        if mass is not None:
            k = float(mass) / float(spec["mass"])
            spec["mass"] = float(mass)
            spec["inertia"] = [[float(f"{x * k:.6g}") + 0.0 for x in row]
                               for row in spec["inertia"]]
            changed["mass_kg"] = float(mass)
        if friction is not None:
            spec["friction"] = float(friction)
            changed["friction"] = float(friction)
        if description is not None:
            spec["description"] = description
            changed["description"] = description
        save_edited(folder, spec)
    if json_out:
        emit_json({"object": name, "folder": str(folder), "changed": changed})
        return
    say(f"edited {name}: " + ", ".join(f"{k} {v}" for k, v in changed.items()))


@objects_app.command("remove")
def objects_remove(
    name: Annotated[str, typer.Argument(help="Object name.")],
    yes: Annotated[bool, typer.Option(
        "--yes", help="Also when it has regions or tasks: they are deleted with it.")] = False,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Delete one of your objects (its folder). One with regions or tasks needs --yes.

    Shipped objects cannot be removed. An object of that name later on the search path
    (e.g. a shipped one hidden by yours) becomes visible again.
    """
    import shutil

    from vftwin.authoring.lifecycle import content_summary
    from vftwin.authoring.store import locked_entry, read_spec

    cat = catalog(catalog_dirs)
    folder = _own_folder(cat, name, "removed")
    with locked_entry(folder):
        has = content_summary(read_spec(folder))
        if has and not yes:
            raise InputError(
                f"{name} has {has}; they would be deleted with it: pass --yes to remove it"
            )
        # one rename is the commit point: the entry is gone at once, never half deleted
        trash = folder.with_name(f".{folder.name}.removed")
        shutil.rmtree(trash, ignore_errors=True)
        folder.rename(trash)
    shutil.rmtree(trash, ignore_errors=True)
    if json_out:
        emit_json({"removed": name, "folder": str(folder)})
        return
    say(f"removed {name} ({folder})" + (f" with {has}" if has else ""))


@tasks_app.command("remove")
def tasks_remove(
    task_id: Annotated[str, typer.Argument(metavar="OBJECT/TASK", help="Task id.")],
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Remove a task; its goal regions stay (`vftwin regions remove` removes those)."""
    from vftwin.authoring.store import edit_entry, save_edited

    cat = catalog(catalog_dirs)
    obj0, task = cat.task(task_id)
    folder = _own_folder(cat, obj0.name, "changed")
    with edit_entry(folder) as (obj, spec):
        if task.name not in (spec.get("tasks") or {}):
            from vftwin.errors import NotFoundError

            raise NotFoundError(f"no task {task_id} (it was removed meanwhile)")
        del spec["tasks"][task.name]
        save_edited(folder, spec)
    if json_out:
        emit_json({"removed": task_id, "goals_kept": list(task.goals)})
        return
    say(f"removed task {task_id}; its goal regions {', '.join(task.goals)} stay")
