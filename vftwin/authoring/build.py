"""Author a catalog object: shape -> planning faces, mesh, mass properties and object.json."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vftwin.authoring import hull, shapes
from vftwin.authoring.faces import canonical_faces
from vftwin.authoring.meshing import (
    TriMesh,
    check_watertight_convex,
    extrude_ring,
    faces_to_mesh,
    mass_properties,
)
from vftwin.authoring.polytope import PlanarFace, volume_and_centroid
from vftwin.authoring.rounding import rounded_ring
from vftwin.errors import InputError
from vftwin.model.objects import NAME_RE, OBJECT_SCHEMA, ObjectModel, object_from_spec

DEFAULT_DENSITY = 1000.0  # kg/m^3: PLA (1240) printed at ~80 % infill; an assumption
MESH_FILE = "mesh.obj"
PREVIEW_FILE = "preview.png"
OBJECT_NAME_RE = re.compile(r"^[a-z0-9_]+$")


def _r(x: float, nd: int = 9) -> float:
    return float(round(float(x), nd)) + 0.0


def _sig(x: float, digits: int = 6) -> float:
    return float(f"{float(x):.{digits}g}") + 0.0


@dataclass(frozen=True)
class Shape:
    """Planning faces and twin mesh of a solid, both in the object frame (origin at centroid)."""

    faces: list[PlanarFace]
    mesh: TriMesh
    spec: dict[str, Any]  # the object.json `shape` entry


@dataclass(frozen=True)
class Authored:
    spec: dict[str, Any]  # object.json content
    mesh: TriMesh
    model: ObjectModel = field(compare=False)


def prism_shape(
    ring: np.ndarray, height: float, round_edges: float | None, shape_spec: dict[str, Any]
) -> Shape:
    """A prism over a convex ring (any orientation), optionally with rounded long edges."""
    ring = shapes.check_cross_section(ring)
    height = shapes.check_length(height, "--height")
    solid_ring = ring if round_edges is None else rounded_ring(ring, round_edges)
    c = np.round(shapes.area_centroid(solid_ring), 12)
    ring, solid_ring = ring - c, solid_ring - c
    faces = shapes.prism_faces(ring, height)
    mesh = faces_to_mesh(faces) if round_edges is None else extrude_ring(solid_ring, height)
    spec = dict(shape_spec)
    if spec.get("kind") == "prism":
        spec["cross_section"] = [[_r(x), _r(y)] for x, y in ring]
        spec["height"] = height
    if round_edges is not None:
        spec["round_edges"] = float(round_edges)
    return Shape(faces, mesh, spec)


def box_shape(width: float, depth: float, height: float, round_edges: float | None) -> Shape:
    w = shapes.check_length(width, "--box W")
    d = shapes.check_length(depth, "--box D")
    h = shapes.check_length(height, "--box H")
    return prism_shape(shapes.rectangle(w, d), h, round_edges, {"kind": "box", "size": [w, d, h]})


def regular_prism_shape(sides: int, side: float, height: float, round_edges: float | None) -> Shape:
    s = shapes.check_length(side, "--side")
    spec = {"kind": "regular_prism", "sides": int(sides), "side": s, "height": float(height)}
    return prism_shape(shapes.regular_polygon(int(sides), s), height, round_edges, spec)


def cross_section_shape(text: str, height: float, round_edges: float | None) -> Shape:
    pts = shapes.parse_points_2d(text, "--prism")
    return prism_shape(pts, height, round_edges, {"kind": "prism"})


def mesh_shape(
    path: Path,
    scale: float = 1.0,
    tolerance: float = hull.DEFAULT_TOLERANCE,
    min_face_fraction: float = hull.DEFAULT_MIN_FACE_FRACTION,
) -> Shape:
    """The convex hull of a mesh or point cloud file, coplanar facets merged."""
    if not scale > 0:
        raise InputError(f"--scale must be positive, got {scale}")
    points = hull.read_points(path, scale)
    faces = hull.hull_faces(points, tolerance, min_face_fraction, where=str(path))
    _, centroid = volume_and_centroid(faces)
    faces = [PlanarFace(f.normal, f.vertices - centroid) for f in faces]
    size = float(np.ptp(np.vstack([f.vertices for f in faces]), axis=0).max())
    if size > shapes.MAX_SIZE:
        raise InputError(
            f"the object is {size:g} units across: coordinates are read as metres; "
            "for a file in millimetres pass --scale 0.001",
            str(path),
        )
    spec = {
        "kind": "mesh",
        "source": path.name,
        "points": int(len(points)),
        "scale": float(scale),
        "merge_tolerance": float(tolerance),
        "min_face_area": float(min_face_fraction),
        "offset": [_r(x) for x in -centroid],
    }
    return Shape(faces, faces_to_mesh(faces), spec)


def _face_spec(f: PlanarFace) -> dict[str, Any]:
    return {
        "normal": [_r(x) for x in f.normal],
        "vertices": [[_r(x) for x in p] for p in f.vertices],
    }


def author(
    name: str,
    shape: Shape,
    *,
    mass: float | None = None,
    density: float | None = None,
    friction: float = 1.0,
    description: str = "",
) -> Authored:
    """The object.json content and mesh of a new object; raises InputError if it is unusable."""
    if not OBJECT_NAME_RE.match(name) or not NAME_RE.match(name):
        raise InputError(f"object name {name!r} must be lower-case letters, digits and _")
    if mass is not None and density is not None:
        raise InputError("give --mass or --density, not both")
    from vftwin.units import check_density, check_friction, check_mass

    check_mass(mass)
    check_density(density)
    check_friction(friction)
    check_watertight_convex(shape.mesh)
    if mass is None and density is None:
        density = DEFAULT_DENSITY
    props = mass_properties(shape.mesh, mass, density)
    faces = canonical_faces(shape.faces)
    spec: dict[str, Any] = {
        "schema": OBJECT_SCHEMA,
        "name": name,
        "description": description,
        "shape": shape.spec,
        "mass": _sig(props.mass),
        "volume": _sig(props.volume),
        "center_of_mass": [_r(x) for x in props.center_of_mass],
        "inertia": [[_sig(x) for x in row] for row in props.inertia],
        "friction": float(friction),
        "mesh": MESH_FILE,
        "preview": PREVIEW_FILE,
        "faces": {str(i + 1): _face_spec(f) for i, f in enumerate(faces)},
        "regions": {},
        "tasks": {},
    }
    model = object_from_spec(json.loads(json.dumps(spec)))
    if not model.parallel_pairs():
        raise InputError(
            f"object {name} has no pair of parallel faces with opposing normals: this "
            "two-finger hand cannot grasp it"
        )
    return Authored(spec, shape.mesh, model)
