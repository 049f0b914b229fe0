"""Writing authored objects into a catalog folder: atomically, and under the entry's lock."""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Any

from vftwin.authoring.build import MESH_FILE, PREVIEW_FILE, Authored
from vftwin.authoring.meshing import TriMesh, obj_text
from vftwin.authoring.objfile import load_mesh
from vftwin.authoring.render import render_png
from vftwin.errors import InputError
from vftwin.model.objects import ObjectModel, object_from_spec
from vftwin.storage import (
    atomic_dir,
    atomic_write_bytes,
    atomic_write_text,
    flock_waiting,
    read_json,
)


def spec_text(spec: dict[str, Any]) -> str:
    return json.dumps(spec, indent=1) + "\n"


def write_new_object(
    catalog_dir: Path,
    authored: Authored,
    replace: bool = False,
    merge: Callable[[dict[str, Any]], dict[str, Any]] | None = None,
) -> Path:
    """Create `catalog_dir/<name>/` with object.json, mesh.obj and preview.png, all or nothing.

    Replacing an entry, `merge(old_spec)` (called under the entry's lock with the spec on disk)
    gives the spec to write instead of `authored.spec`: how the old regions and tasks are kept.
    """
    name = authored.spec["name"]
    final = Path(catalog_dir) / name
    replacing = replace and (final / "object.json").is_file()
    try:
        with locked_entry(final) if replacing else nullcontext():
            spec = merge(read_spec(final)) if (replacing and merge) else authored.spec
            model = object_from_spec(json.loads(json.dumps(spec)), final)  # what is written loads
            png = render_png(model, authored.mesh)
            with atomic_dir(final, replace=replace) as tmp:
                (tmp / MESH_FILE).write_text(obj_text(authored.mesh, name))
                (tmp / PREVIEW_FILE).write_bytes(png)
                (tmp / "object.json").write_text(spec_text(spec))
    except OSError:  # FileExistsError, or ENOTEMPTY: another process renamed it in first
        if replace or not final.exists():
            raise
        raise InputError(already_exists(name, catalog_dir)) from None
    return final


def already_exists(name: str, catalog_dir: Path, spec: dict[str, Any] | None = None) -> str:
    """The "already exists" message: what is there, and what each way on does to it."""
    from vftwin.authoring.lifecycle import content_summary

    has = content_summary(spec or {})
    return (
        f"object {name} already exists in {catalog_dir}"
        + (f" with {has}" if has else "")
        + f"; `vftwin objects edit {name}` changes its mass or friction; --force replaces its "
        "shape, keeping the regions and tasks that still fit and refusing if any would be "
        "lost (add --discard-tasks to drop those)"
    )


def read_spec(folder: Path) -> dict[str, Any]:
    spec = read_json(folder / "object.json", "object file")
    if not isinstance(spec, dict):
        raise InputError("expected a JSON object at the top level", str(folder / "object.json"))
    return spec


LOCK_TIMEOUT_S = 60.0
LOCK_POLL_S = 0.01


@contextmanager
def locked_entry(folder: Path) -> Iterator[None]:
    """Hold the lock of one catalog entry: an exclusive flock on its folder.

    The folder itself is the lock, so no lock file is left in or beside the entry; another
    writer waits up to LOCK_TIMEOUT_S, then gets InputError.
    """
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        flock_waiting(fd, LOCK_TIMEOUT_S, "another vftwin command has held the lock on this "
                      f"object for {LOCK_TIMEOUT_S:g} s", str(folder), LOCK_POLL_S)
        yield
    finally:
        os.close(fd)  # releases the lock


@contextmanager
def edit_entry(folder: Path) -> Iterator[tuple[ObjectModel, dict[str, Any]]]:
    """A locked read-modify-write of a catalog entry.

    Yields the object as it is on disk now, read under the lock, and its spec; the caller
    edits the spec and calls `save_edited` inside the block. Two concurrent edits thus
    apply one after the other: neither is lost, and a name check sees the other's entry.
    """
    with locked_entry(folder):
        spec = read_spec(folder)
        yield object_from_spec(json.loads(json.dumps(spec)), folder), spec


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
