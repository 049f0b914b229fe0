"""Read the catalog's OBJ meshes back (vertices and triangular faces only)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vftwin.authoring.meshing import TriMesh
from vftwin.errors import InputError
from vftwin.storage import read_bytes_limited


def load_mesh(path: Path) -> TriMesh:
    verts: list[list[float]] = []
    tris: list[list[int]] = []
    lines = read_bytes_limited(path, "mesh file").decode("utf-8", "replace").splitlines()
    for n, line in enumerate(lines, 1):
        parts = line.split()
        if not parts:
            continue
        try:
            if parts[0] == "v":
                verts.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) for p in parts[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                tris += [[idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1)]
        except ValueError:
            raise InputError(f"line {n}: expected numbers, got {line[:40]!r}", str(path)) from None
    if not verts or not tris:
        raise InputError("no vertices or faces in the mesh", str(path))
    return TriMesh(np.array(verts, dtype=float), np.array(tris, dtype=np.int64))
