"""A JSON description of an object for people and scripts (`vftwin objects show NAME --json`)."""

from __future__ import annotations

from typing import Any

import numpy as np
from shapely.geometry import MultiPoint, Polygon

from vftwin.authoring.meshing import TriMesh
from vftwin.authoring.objfile import load_mesh
from vftwin.model.geometry import Face
from vftwin.model.objects import ObjectModel


def _v(a: np.ndarray, nd: int = 9) -> list[float]:
    return [float(round(float(x), nd)) + 0.0 for x in a]


def _poly(p: Polygon) -> list[list[float]]:
    return [_v(np.array(c)) for c in p.exterior.coords[:-1]]


def edge_directions(face: Face) -> list[list[float]]:
    """Unit directions along the face's edges, both senses: candidate distal directions."""
    out: list[tuple[float, ...]] = []
    for a, b in face.edges():
        e = (b - a) / np.linalg.norm(b - a)
        for d in (e, -e):
            k = tuple(float(round(float(x), 9)) + 0.0 for x in d)
            if all(np.linalg.norm(np.array(k) - np.array(o)) > 1e-6 for o in out):
                out.append(k)
    return [list(k) for k in sorted(out, reverse=True)]


def flat_polygon(face: Face, mesh: TriMesh) -> Polygon | None:
    """The part of a planning face that the mesh really has flat (rounded edges shrink it)."""
    on = np.abs((mesh.vertices - face.centroid) @ face.normal) < 1e-7
    if on.sum() < 3:
        return None
    hull = MultiPoint([tuple(p) for p in face.to_2d(mesh.vertices[on])]).convex_hull
    if not isinstance(hull, Polygon) or hull.area >= face.area * (1 - 1e-9):
        return None
    return hull if hull.exterior.is_ccw else Polygon(list(hull.exterior.coords)[::-1])


def _face(obj: ObjectModel, fid: str, mesh: TriMesh | None) -> dict[str, Any]:
    f = obj.faces[fid]
    d: dict[str, Any] = {
        "id": fid,
        "normal": _v(f.normal),
        "vertices": [_v(p) for p in f.vertices],
        "frame": {"origin": _v(f.centroid), "u_axis": _v(f.u_axis), "v_axis": _v(f.v_axis)},
        "polygon": _poly(f.polygon),
        "area": float(round(f.area, 12)),
        "neighbours": sorted(obj.adjacency[fid], key=_id_key),
        "opposite": obj.opposite_face(fid),
    }
    flat = flat_polygon(f, mesh) if mesh is not None else None
    if flat is not None:
        d["flat_polygon"] = _poly(flat)
    return d


def _id_key(fid: str) -> tuple[int, str]:
    return (int(fid), fid) if fid.isdigit() else (1 << 30, fid)


def _mesh(obj: ObjectModel) -> TriMesh | None:
    if obj.mesh and obj.folder is not None and (obj.folder / obj.mesh).is_file():
        return load_mesh(obj.folder / obj.mesh)
    return None


def describe_object(obj: ObjectModel) -> dict[str, Any]:
    """Every face (id, outward normal, 3-D vertices, 2-D frame, polygon), pairs, regions, tasks.

    Units are metres; the face frame has its origin at the face's area centroid, `u_axis`
    along the first edge (vertices[0] -> vertices[1]) and `v_axis` = normal x u_axis.
    `polygon` and region polygons are (u, v) in that frame, counter-clockwise.
    """
    mesh = _mesh(obj)
    pairs = []
    for a, b in obj.parallel_pairs():
        fa, fb = obj.faces[a], obj.faces[b]
        pairs.append(
            {
                "faces": [a, b],
                "normal": _v(fa.normal),
                "width": float(round(float((fa.centroid - fb.centroid) @ fa.normal), 9)),
                "distal_directions": edge_directions(fa),
            }
        )
    return {
        "name": obj.name,
        "description": obj.description,
        "folder": str(obj.folder) if obj.folder else None,
        "units": "m",
        "shape": obj.shape,
        "mass": obj.mass,
        "friction": obj.friction,
        "volume": float(round(obj.volume, 12)),
        "mesh": obj.mesh,
        "frame_note": "face frame: origin at the face's area centroid, u_axis along "
        "vertices[0] -> vertices[1], v_axis = normal x u_axis",
        "faces": [_face(obj, fid, mesh) for fid in obj.faces],
        "parallel_pairs": pairs,
        "regions": [
            {
                "name": r.name,
                "face": r.face,
                "polygon": _poly(r.polygon),
                "area": float(round(r.polygon.area, 12)),
            }
            for r in obj.regions.values()
        ],
        "tasks": [
            {
                "id": t.id,
                "name": t.name,
                "start": {
                    "left_face": t.start.left_face,
                    "right_face": t.start.right_face,
                    "distal": list(t.start.distal),
                    "d_left": t.start.d_left,
                    "d_right": t.start.d_right,
                    "z": t.start.z,
                },
                "goals": list(t.goals),
                "has_reference": t.reference is not None,
            }
            for t in obj.tasks.values()
        ],
    }
