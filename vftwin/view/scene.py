"""Plotly traces of an object in its own frame: the mesh, face numbers, regions, pads, contacts.

Everything is drawn in millimetres (hover shows mm) in the object frame. Colours come from
`vftwin.palette`. Polygons are convex (faces, regions, contact regions), so a fan triangulates.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from vftwin import palette
from vftwin.model.geometry import unit
from vftwin.model.objects import ObjectModel

MM = 1e3
LIFT = 4e-4  # m: regions just above their face, contacts above regions, pads above contacts
LABEL_OUT = 4e-3  # m: face numbers this far out of their face, so the solid does not hide them


def _fan(polys: Iterable[np.ndarray]) -> tuple[np.ndarray, list[int], list[int], list[int]]:
    pts: list[np.ndarray] = []
    i: list[int] = []
    j: list[int] = []
    k: list[int] = []
    n = 0
    for p in polys:
        if len(p) < 3:
            continue
        pts.append(p)
        for t in range(1, len(p) - 1):
            i.append(n)
            j.append(n + t)
            k.append(n + t + 1)
        n += len(p)
    return (np.vstack(pts) if pts else np.zeros((0, 3))), i, j, k


def polygon_mesh(polys: list[np.ndarray], colour: str, name: str, opacity: float = 1.0,
                 hover: str | None = None, legend: bool = True) -> dict[str, Any]:
    """One Mesh3d trace of flat convex polygons (object-frame metres)."""
    p, i, j, k = _fan(polys)
    p = p * MM
    return {
        "type": "mesh3d", "name": name, "x": p[:, 0].tolist(), "y": p[:, 1].tolist(),
        "z": p[:, 2].tolist(), "i": i, "j": j, "k": k, "color": colour, "opacity": opacity,
        "flatshading": True, "showlegend": legend, "hoverinfo": "name" if hover is None else "text",
        "text": hover, "lighting": {"ambient": 0.9, "diffuse": 0.2},
    }


def outline(polys: list[np.ndarray], colour: str, name: str, width: float = 4,
            legend: bool = True, dash: str = "solid") -> dict[str, Any]:
    """One Scatter3d line trace of closed outlines (None separates them)."""
    xs: list[float | None] = []
    ys: list[float | None] = []
    zs: list[float | None] = []
    for p in polys:
        if len(p) < 2:
            continue
        q = np.vstack([p, p[:1]]) * MM
        xs += q[:, 0].tolist() + [None]
        ys += q[:, 1].tolist() + [None]
        zs += q[:, 2].tolist() + [None]
    return {"type": "scatter3d", "mode": "lines", "name": name, "x": xs, "y": ys, "z": zs,
            "line": {"color": colour, "width": width, "dash": dash}, "showlegend": legend,
            "hoverinfo": "name"}


def face_polygon_3d(obj: ObjectModel, face_id: str, poly2: Any, lift: float) -> np.ndarray:
    """A face-frame polygon (coordinate list or shapely polygon) as object-frame 3-D points."""
    face = obj.faces[str(face_id)]
    if hasattr(poly2, "exterior"):
        coords = np.asarray(poly2.exterior.coords[:-1]) if not poly2.is_empty else np.zeros((0, 2))
    else:
        coords = np.asarray(poly2, dtype=float).reshape(-1, 2)
        if len(coords) > 1 and np.allclose(coords[0], coords[-1]):
            coords = coords[:-1]
    if len(coords) < 3:
        return np.zeros((0, 3))
    return face.to_3d(coords) + lift * face.normal


def object_traces(obj: ObjectModel) -> list[dict[str, Any]]:
    """The solid, its face edges and its face numbers."""
    faces = [f.vertices for f in obj.faces.values()]
    body = polygon_mesh(faces, palette.BODY, "object", opacity=1.0, legend=False)
    body["hoverinfo"] = "skip"
    body["lighting"] = {"ambient": 0.8, "diffuse": 0.35, "specular": 0.0}
    edges = outline(faces, palette.EDGE, "face edges", width=2, legend=False)
    edges["hoverinfo"] = "skip"
    cen = np.array([f.centroid + LABEL_OUT * f.normal for f in obj.faces.values()]) * MM
    labels = {
        "type": "scatter3d", "mode": "text", "name": "face numbers", "x": cen[:, 0].tolist(),
        "y": cen[:, 1].tolist(), "z": cen[:, 2].tolist(), "text": list(obj.faces),
        "textfont": {"size": 18, "color": "#000000"}, "showlegend": False,
        "hovertext": [f"face {fid}" for fid in obj.faces], "hoverinfo": "text",
    }
    return [body, edges, labels]


def region_traces(obj: ObjectModel, goals: list[str], starts: list[tuple[str, Any]],
                  others: list[str] | None = None) -> list[dict[str, Any]]:
    """Goal regions (named), start contacts (face, polygon) and other regions (outlined)."""
    out = []
    gp = [face_polygon_3d(obj, obj.regions[g].face, obj.regions[g].polygon, LIFT) for g in goals]
    out.append(polygon_mesh(gp, palette.GOAL, "goal region", opacity=0.55,
                            hover=None))
    sp = [face_polygon_3d(obj, f, p, 1.5 * LIFT) for f, p in starts]
    out.append(polygon_mesh(sp, palette.START, "start contact", opacity=0.7))
    if others:
        op = [face_polygon_3d(obj, obj.regions[r].face, obj.regions[r].polygon, LIFT)
              for r in others]
        out.append(outline(op, palette.GOAL, "other region", width=3, dash="dash"))
    return out


def pad_rectangle(obj: ObjectModel, snapshot: dict[str, Any], side: str,
                  finger_length: float, pad_height: float) -> np.ndarray:
    """The pad's rectangle on its face (object frame), from a plan snapshot's state:
    along `distal` from the face's proximal edge less d to a finger length further, `z` along
    the hand normal from the left face's centroid, one pad height wide (docs/formats.md)."""
    st = snapshot["state"]
    face = obj.faces[str(st[f"{side}_face"])]
    distal = unit(st["distal"])
    nh = unit(st.get("hand_normal") or np.cross(distal, obj.faces[str(st["left_face"])].normal))
    s0 = float((face.vertices @ distal).min())
    t0 = float(obj.faces[str(st["left_face"])].centroid @ nh) + float(st["z"])
    d = float(st[f"d_{side}"])
    base = face.normal * float(face.centroid @ face.normal)
    lift = 3 * LIFT
    return np.array([base + s * distal + t * nh + lift * face.normal for s, t in (
        (s0 - d, t0 - pad_height / 2), (s0 - d + finger_length, t0 - pad_height / 2),
        (s0 - d + finger_length, t0 + pad_height / 2), (s0 - d, t0 + pad_height / 2))])


def scene_layout(obj: ObjectModel) -> dict[str, Any]:
    ext = np.ptp(obj.vertices, axis=0) * MM
    half = float(max(ext)) * 0.75
    c = obj.vertices.mean(axis=0) * MM
    axis = {"title": "", "showbackground": False, "showgrid": True, "gridcolor": "#e6e6e6",
            "zeroline": False, "ticksuffix": " mm"}
    return {
        "xaxis": {**axis, "range": [c[0] - half, c[0] + half], "title": "x"},
        "yaxis": {**axis, "range": [c[1] - half, c[1] + half], "title": "y"},
        "zaxis": {**axis, "range": [c[2] - half, c[2] + half], "title": "z"},
        "aspectmode": "cube",
        "camera": {"eye": {"x": 1.05, "y": -1.05, "z": 0.7}},
    }
