"""The object catalog: a search path of folders holding `<name>/object.json`."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path

from vftwin.errors import InputError, NotFoundError, VftwinError
from vftwin.model.objects import ObjectModel, Task, load_object_file
from vftwin.schemas.base import LABEL_CHARS, LABEL_RE, NAME_CHARS, NAME_MAX, NAME_RE

ENV_CATALOG = "VFTWIN_CATALOG"
ENV_DATA_DIR = "VFTWIN_DATA_DIR"  # overrides the per-user data folder (the tests set it)


def shipped_catalog() -> Path:
    return Path(__file__).resolve().parents[2] / "objects"


def user_catalog() -> Path:
    """The per-user catalog: where `objects new` writes when no folder is named.

    ``$VFTWIN_DATA_DIR/objects`` if that is set, else ``objects/`` in the platform's user data
    folder (``~/.local/share/vftwin/objects`` on Linux), so a user's objects survive a fresh
    clone and the shipped catalog stays as shipped. It need not exist yet.
    """
    base = os.environ.get(ENV_DATA_DIR)
    if base:
        return Path(base) / "objects"
    import platformdirs

    return platformdirs.user_data_path("vftwin", appauthor=False) / "objects"


def _named_dirs(extra: Sequence[Path | str] | None, must_exist: bool) -> list[Path]:
    """``--catalog`` folders, then ``VFTWIN_CATALOG``'s; a folder that is not there is an error."""
    named = [(Path(p), "--catalog") for p in (extra or [])]
    env = os.environ.get(ENV_CATALOG, "")
    named += [(Path(p), ENV_CATALOG) for p in env.split(os.pathsep) if p]
    for d, source in named:
        if d.exists() and not d.is_dir():
            raise InputError(f"catalog folder {d} (from {source}) is not a folder")
        if must_exist and not d.exists():
            raise InputError(f"catalog folder {d} (from {source}) does not exist")
    return [d for d, _ in named]


def catalog_path(extra: Sequence[Path | str] | None = None, must_exist: bool = True) -> list[Path]:
    """Named folders first (``--catalog``, then ``VFTWIN_CATALOG``), then the per-user
    catalog, the shipped one last."""
    dirs = _named_dirs(extra, must_exist)
    dirs.append(user_catalog())
    dirs.append(shipped_catalog())
    seen: list[Path] = []
    for d in dirs:
        if d not in seen:
            seen.append(d)
    return seen


def check_name(name: str, what: str = "object name") -> str:
    """A catalog name, never a path: InputError naming the allowed characters otherwise.

    Object names are lower-case (they are folder names); task names may have capitals."""
    task = what.startswith("task")
    pattern, chars = (LABEL_RE, LABEL_CHARS) if task else (NAME_RE, NAME_CHARS)
    if not isinstance(name, str) or len(name) > NAME_MAX or not pattern.match(name):
        raise InputError(
            f"{what} {name!r} is not a name: use {chars} (at most {NAME_MAX}); "
            "paths go only through options that take paths (--catalog, --from-mesh, plan files)"
        )
    return name


class Catalog:
    def __init__(self, dirs: Iterable[Path | str] | None = None, must_exist: bool = True) -> None:
        self.dirs = catalog_path(list(dirs or []), must_exist)
        self._cache: dict[str, ObjectModel] = {}

    @property
    def user_dir(self) -> Path:
        """Where new objects are written: the first named folder, else the per-user catalog."""
        return self.dirs[0]

    def is_shipped(self, folder: Path) -> bool:
        """Is `folder` (an object's folder) part of the shipped catalog?"""
        return folder.resolve().parent == shipped_catalog().resolve()

    def locate(self, name: str) -> Path | None:
        check_name(name, "object name")
        for d in self.dirs:
            f = d / name / "object.json"
            if f.is_file():
                return f
        return None

    def names(self) -> list[str]:
        found: dict[str, None] = {}
        for d in self.dirs:
            if d.is_dir():
                for f in sorted(d.glob("*/object.json")):
                    if NAME_RE.match(f.parent.name):  # other folders are no catalog entries
                        found.setdefault(f.parent.name, None)
        return sorted(found)

    def load(self, name: str) -> ObjectModel:
        if name not in self._cache:
            f = self.locate(name)
            if f is None:
                raise NotFoundError(
                    f"no object {name!r} in the catalog "
                    f"(searched {', '.join(str(d) for d in self.dirs)}); "
                    "`vftwin objects list` shows what there is"
                )
            obj = load_object_file(f)
            if obj.name != name:
                raise InputError(f"name: expected the folder's name {name!r}, got {obj.name!r}",
                                 str(f))
            self._cache[name] = obj
        return self._cache[name]

    def scan(self) -> tuple[list[ObjectModel], list[tuple[str, str]]]:
        """Every object that loads, and (name, error) of every one that does not."""
        good: list[ObjectModel] = []
        broken: list[tuple[str, str]] = []
        for n in self.names():
            try:
                good.append(self.load(n))
            except VftwinError as e:
                broken.append((n, str(e)))
        return good, broken

    def invalidate(self, name: str | None = None) -> None:
        if name is None:
            self._cache.clear()
        else:
            self._cache.pop(name, None)

    def task(self, task_id: str) -> tuple[ObjectModel, Task]:
        if "/" not in task_id:
            raise NotFoundError(f"task id {task_id!r} must look like OBJECT/TASK (square_prism/1)")
        oname, tname = task_id.split("/", 1)
        check_name(oname, "object name")
        check_name(tname, "task name")
        obj = self.load(oname)
        return obj, obj.task(tname)

    def task_ids(self, object_name: str | None = None) -> list[str]:
        names = [object_name] if object_name else self.names()
        out = []
        for n in names:
            obj = self.load(n)
            out += [t.id for t in obj.tasks.values()]
        return out
