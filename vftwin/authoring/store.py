"""Writing authored objects into a catalog folder, atomically."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from vftwin.authoring.build import MESH_FILE, PREVIEW_FILE, Authored
from vftwin.authoring.meshing import TriMesh, obj_text
from vftwin.authoring.objfile import load_mesh
from vftwin.authoring.render import render_png
from vftwin.errors import InputError
from vftwin.model.objects import ObjectModel, object_from_spec
from vftwin.storage import atomic_dir, atomic_write_bytes, atomic_write_text


def spec_text(spec: dict[str, Any]) -> str:
    return json.dumps(spec, indent=1) + "\n"


def write_new_object(catalog_dir: Path, authored: Authored, replace: bool = False) -> Path:
    """Create `catalog_dir/<name>/` with object.json, mesh.obj and preview.png, all or nothing."""
    name = authored.spec["name"]
    final = Path(catalog_dir) / name
    png = render_png(authored.model, authored.mesh)
    try:
        with atomic_dir(final, replace=replace) as tmp:
            (tmp / MESH_FILE).write_text(obj_text(authored.mesh, name))
            (tmp / PREVIEW_FILE).write_bytes(png)
            (tmp / "object.json").write_text(spec_text(authored.spec))
    except FileExistsError:
        raise InputError(
            f"object {name} already exists in {catalog_dir}; pass --force to replace it"
        ) from None
    return final


def read_spec(folder: Path) -> dict[str, Any]:
    return json.loads((folder / "object.json").read_text())


def object_mesh(obj: ObjectModel) -> TriMesh | None:
    if obj.mesh and obj.folder is not None and (obj.folder / obj.mesh).is_file():
        return load_mesh(obj.folder / obj.mesh)
    return None


def save_edited(folder: Path, spec: dict[str, Any]) -> ObjectModel:
    """Validate an edited spec with the catalog loader, then write preview and object.json.

    object.json is written last and atomically: it is the commit point, so an interrupted edit
    leaves at worst a stale preview beside the old, valid object.
    """
    model = object_from_spec(json.loads(json.dumps(spec)), folder)
    preview = spec.get("preview")
    if preview:
        atomic_write_bytes(folder / preview, render_png(model, object_mesh(model)))
    atomic_write_text(folder / "object.json", spec_text(spec))
    return model
