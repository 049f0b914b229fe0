"""Generated region layouts: a face cut into named rows x columns cells.

Cells split the face's bounding box in its 2-D frame into equal parts, `u` into columns (column 1
at the lowest u) and `v` into rows (row 1 at the highest v: the top row of a prism's side face,
whose v is +z), each clipped to the face polygon. Names are `<prefix>f<face>_r<row>c<col>`.
"""

from __future__ import annotations

from dataclasses import dataclass

from shapely.geometry import Polygon, box

from vftwin.authoring.regions3d import min_goal_area
from vftwin.errors import InputError
from vftwin.model.geometry import Face
from vftwin.model.objects import ObjectModel

MAX_CELLS = 400  # per face: more is a typo, and a preview nobody can read


@dataclass(frozen=True)
class Cell:
    name: str
    face: str
    row: int
    col: int
    polygon: Polygon  # face frame


def cell_name(prefix: str, face: str, row: int, col: int) -> str:
    return f"{prefix}f{face}_r{row}c{col}"


def face_grid(face: Face, rows: int, cols: int, prefix: str = "") -> list[Cell]:
    """The cells of one face; InputError if the grid does not fit (a cell below a pad)."""
    if rows < 1 or cols < 1:
        raise InputError(f"--rows and --cols must be at least 1 (got {rows} x {cols})")
    if rows * cols > MAX_CELLS:
        raise InputError(f"a {rows} x {cols} grid has more than {MAX_CELLS} cells per face")
    u0, v0, u1, v1 = face.polygon.bounds
    du, dv = (u1 - u0) / cols, (v1 - v0) / rows
    floor = min_goal_area()
    cells = []
    for r in range(1, rows + 1):
        top = v1 - (r - 1) * dv
        for c in range(1, cols + 1):
            left = u0 + (c - 1) * du
            raw = box(left, top - dv, left + du, top).intersection(face.polygon)
            poly = raw if isinstance(raw, Polygon) else Polygon()
            if poly.area < floor:
                raise InputError(
                    f"a {rows} x {cols} grid does not fit face {face.id} "
                    f"({(u1 - u0) * 1e3:.1f} x {(v1 - v0) * 1e3:.1f} mm): cell r{r}c{c} is "
                    f"{poly.area * 1e6:.1f} mm², smaller than a pad's footprint "
                    f"({floor * 1e6:.0f} mm², the planner's min_contact_area); use fewer cells"
                )
            cells.append(Cell(cell_name(prefix, face.id, r, c), face.id, r, c, poly))
    return cells


def object_grid(
    obj: ObjectModel, faces: list[str], rows: int, cols: int, prefix: str = ""
) -> list[Cell]:
    for f in faces:
        if f not in obj.faces:
            raise InputError(f"face {f!r} does not exist (faces: {', '.join(obj.faces)})")
    return [c for f in faces for c in face_grid(obj.faces[f], rows, cols, prefix)]
