"""Preview pictures: two opposite views, faces numbered, start contacts, goal regions.

Drawn with matplotlib (Agg, no display) from an orthographic projection of our own: on a convex
solid the faces that point at the viewer never overlap, so no depth sorting is needed.
"""

from __future__ import annotations

import io
import math

import numpy as np
from shapely.geometry import MultiPoint
from shapely.geometry import Polygon as ShapelyPolygon

from vftwin import palette
from vftwin.authoring.contact import start_contacts
from vftwin.authoring.meshing import TriMesh, faces_to_mesh
from vftwin.authoring.polytope import PlanarFace
from vftwin.errors import VftwinError
from vftwin.model.objects import ObjectModel

AZIMUTH = math.radians(-30.0)  # face-on to one side of a hexagon, 60 deg to its neighbours
ELEVATION = math.radians(28.0)
START_COLOUR = palette.START
GOAL_COLOUR = palette.GOAL
BODY_COLOUR = np.array(palette.rgb01(palette.BODY)[:3])


def _view(az: float, el: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(towards the viewer, screen right, screen up) for a camera at azimuth/elevation."""
    d = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    right = np.cross(-d, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    return d, right, np.cross(right, -d)


def _shade(normal: np.ndarray, towards: np.ndarray, right: np.ndarray, up: np.ndarray) -> tuple:
    light = towards + 0.8 * up - 0.5 * right
    light /= np.linalg.norm(light)
    k = 0.62 + 0.38 * max(0.0, float(normal @ light))
    return tuple(np.clip(BODY_COLOUR * k, 0, 1))


def _flat_patches(mesh: TriMesh) -> list[tuple[np.ndarray, np.ndarray]]:
    """The mesh's triangles grouped into planar patches: (normal, vertices) each."""
    v = mesh.vertices[mesh.triangles]
    tri_n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    tri_n /= np.linalg.norm(tri_n, axis=1)[:, None]
    keys = np.round(tri_n, 5) + 0.0
    uniq, inv = np.unique(keys, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    return [(tri_n[inv == k][0], v[inv == k].reshape(-1, 3)) for k in range(len(uniq))]


def region_labels(obj: ObjectModel, names: list[str]) -> list[tuple[str, str, np.ndarray]]:
    """(name, face, object-frame point) of each named region: where its label goes."""
    out = []
    for n in names:
        poly = obj.regions[n].polygon
        c = poly.centroid if poly.centroid.within(poly) else poly.representative_point()
        fid = obj.regions[n].face
        out.append((n, fid, obj.faces[fid].to_3d(np.array([[c.x, c.y]]))[0]))
    return out


def _draw_labels(ax, obj: ObjectModel, proj, visible: dict, labels: list) -> None:  # noqa: ANN001
    for name, fid, p in labels:
        if fid not in visible:
            continue
        x, y = proj(p + 2e-5 * obj.faces[fid].normal)[0]
        ax.text(x, y, name, ha="center", va="center", fontsize=6.5, zorder=6,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75})


def _panel(ax, obj: ObjectModel, mesh: TriMesh, view: tuple, starts, goals, rounded: bool,  # noqa: ANN001
           labels: list | None = None) -> None:
    from matplotlib.patches import Polygon as MplPolygon

    towards, right, up = view

    def proj(p: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(p)
        return np.column_stack([p @ right, p @ up]) * 1e3  # mm on the page

    for n, pts in _flat_patches(mesh):
        if n @ towards > 1e-9:
            c = _shade(n, towards, right, up)
            hull = MultiPoint([tuple(p) for p in proj(pts)]).convex_hull
            if isinstance(hull, ShapelyPolygon):
                ax.add_patch(
                    MplPolygon(
                        np.asarray(hull.exterior.coords), closed=True, fc=c, ec=c, lw=0.5, zorder=1
                    )
                )
    visible = {fid: f for fid, f in obj.faces.items() if f.normal @ towards > 1e-6}
    for f in visible.values():
        ax.add_patch(
            MplPolygon(
                proj(f.vertices),
                closed=True,
                fill=False,
                ec="#333333",
                lw=0.8 if rounded else 1.2,
                ls=(0, (3, 2)) if rounded else "-",
                zorder=2,
            )
        )
    lift = 2e-5  # m: draw regions just above their face
    for polys, colour, alpha in ((goals, GOAL_COLOUR, 0.40), (starts, START_COLOUR, 0.55)):
        for fid, poly in polys:
            if fid not in visible or poly.is_empty:
                continue
            face = obj.faces[fid]
            p3 = face.to_3d(np.asarray(poly.exterior.coords[:-1])) + lift * face.normal
            ax.add_patch(
                MplPolygon(
                    proj(p3), closed=True, fc=colour, ec=colour, alpha=alpha, lw=1.0, zorder=3
                )
            )
    for fid, f in visible.items():
        x, y = proj(f.centroid)[0]
        size = 8 + 5 * min(1.0, float(f.normal @ towards) * 1.6)
        ax.text(
            x,
            y,
            fid,
            ha="center",
            va="center",
            fontsize=size,
            fontweight="bold",
            zorder=5,
            bbox={
                "boxstyle": "circle,pad=0.25",
                "fc": "white",
                "ec": "#333333",
                "lw": 0.8,
                "alpha": 0.9,
            },
        )
    if labels:
        _draw_labels(ax, obj, proj, visible, labels)
    ax.set_aspect("equal")
    ax.axis("off")


def _axes_glyph(ax, view: tuple) -> None:  # noqa: ANN001
    _, right, up = view
    for vec, label, colour in (
        ((1, 0, 0), "x", "#c03030"),
        ((0, 1, 0), "y", "#2a8a2a"),
        ((0, 0, 1), "z", "#3050c0"),
    ):
        d = np.array([np.dot(vec, right), np.dot(vec, up)]) * 0.08
        ax.annotate(
            "",
            xy=(0.12 + d[0], 0.1 + d[1]),
            xytext=(0.12, 0.1),
            xycoords="axes fraction",
            arrowprops={"arrowstyle": "->", "color": colour},
        )
        ax.text(
            0.12 + d[0] * 1.3,
            0.1 + d[1] * 1.3,
            label,
            transform=ax.transAxes,
            color=colour,
            fontsize=9,
            ha="center",
            va="center",
        )


MAX_TASK_COLUMNS = 4


def _task_overlays(obj: ObjectModel, name: str, hand_name: str) -> tuple[list, list]:
    t = obj.tasks[name]
    goals = [(obj.regions[g].face, obj.regions[g].polygon) for g in t.goals]
    try:
        contact = start_contacts(obj, t.start, hand_name)
    except (VftwinError, KeyError, ValueError):
        return [], goals  # the picture still helps to find what is wrong with the grasp
    return [(t.start.left_face, contact["left"]), (t.start.right_face, contact["right"])], goals


def render_png(
    obj: ObjectModel,
    mesh: TriMesh | None = None,
    task: str | None = None,
    hand_name: str = "reference",
    region_names: bool = False,
) -> bytes:
    """PNG bytes: the faces numbered, then per task its start contacts and goals (palette).

    Two rows: a view from +x -y above and the opposite view from below, so that every face of
    a prism is seen. The first column shows the regions no task uses; with `task`, only it.
    With `region_names`, each region shown carries its name.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    if mesh is None:
        mesh = faces_to_mesh([PlanarFace(f.normal, f.vertices) for f in obj.faces.values()])
    names = [obj.task(task).name] if task else list(obj.tasks)
    shown, hidden = names[:MAX_TASK_COLUMNS], names[MAX_TASK_COLUMNS:]
    used = {g for t in obj.tasks.values() for g in t.goals}
    free = [(r.face, r.polygon) for n, r in obj.regions.items() if n not in used]
    columns = [("faces" + (" and unused regions" if free else ""), [], free)]
    named = [[n for n in obj.regions if n not in used]]
    for n in shown:
        starts, goals = _task_overlays(obj, n, hand_name)
        label = f"task {n}: " + ", ".join(obj.tasks[n].goals)
        columns.append((label if len(label) < 38 else label[:35] + "...", starts, goals))
        named.append(list(obj.tasks[n].goals))
    rounded = bool(obj.shape.get("round_edges"))
    ncol = len(columns)
    fig = Figure(figsize=(max(3.1 * ncol, 6.2), 7.0), dpi=100)
    views = [_view(AZIMUTH, ELEVATION), _view(AZIMUTH + math.pi, -ELEVATION)]
    axes, lims = [], []
    for c, (label, starts, goals) in enumerate(columns):
        for r, view in enumerate(views):
            ax = fig.add_axes((c / ncol + 0.005, 0.45 - 0.42 * r + 0.005, 1 / ncol - 0.01, 0.40))
            _panel(ax, obj, mesh, view, starts, goals, rounded,
                   region_labels(obj, named[c]) if region_names else None)
            if c == 0:
                _axes_glyph(ax, view)
            if r == 0:
                ax.set_title(label, fontsize=9, color="#222222")
            ax.autoscale_view()
            axes.append(ax)
            lims.append((ax.get_xlim(), ax.get_ylim()))
    half = max(max(x[1] - x[0], y[1] - y[0]) for x, y in lims) * 0.58
    box = fig.get_size_inches() * np.array([1 / ncol - 0.01, 0.40])
    for ax, (x, y) in zip(axes, lims, strict=True):
        cx, cy = (x[0] + x[1]) / 2, (y[0] + y[1]) / 2
        hx, hy = (
            (half, half * box[1] / box[0]) if box[0] < box[1] else (half * box[0] / box[1], half)
        )
        ax.set_xlim(cx - hx, cx + hx)
        ax.set_ylim(cy - hy, cy + hy)
    ext = np.ptp(obj.vertices, axis=0) * 1e3
    head = f"{obj.name}   {ext[0]:.1f} x {ext[1]:.1f} x {ext[2]:.1f} mm   {obj.mass * 1e3:.1f} g"
    if rounded:
        head += f"   long edges rounded, r = {float(obj.shape['round_edges']) * 1e3:g} mm"
    fig.text(0.5, 0.955, head, ha="center", fontsize=12, fontweight="bold")
    legend = "top row: seen from +x -y, above; bottom row: from -x +y, below; numbers: face ids"
    if len(columns) > 1:
        legend += "; red-orange: start contacts; blue: goal regions"
    if rounded:
        legend += "; dashed: planning faces"
    fig.text(0.5, 0.915, legend, ha="center", fontsize=8.5, color="#333333")
    if hidden:
        fig.text(
            0.5,
            0.012,
            f"{len(hidden)} more task(s): vftwin objects render {obj.name} --task NAME",
            ha="center",
            fontsize=8,
            color="#777777",
        )
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    return buf.getvalue()
