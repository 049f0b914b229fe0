"""The object catalog: a search path of folders holding `<name>/object.json`."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path

from vftwin.errors import InputError, NotFoundError, VftwinError
from vftwin.model.objects import ObjectModel, Task, load_object_file
from vftwin.schemas.base import LABEL_CHARS, LABEL_RE, NAME_CHARS, NAME_MAX, NAME_RE

ENV_CATALOG = "VFTWIN_CATALOG"


def shipped_catalog() -> Path:
    return Path(__file__).resolve().parents[2] / "objects"


def catalog_path(extra: Sequence[Path | str] | None = None) -> list[Path]:
    """User folders first (``--catalog``, then ``VFTWIN_CATALOG``), the shipped one last."""
    dirs: list[Path] = [Path(p) for p in (extra or [])]
    env = os.environ.get(ENV_CATALOG, "")
    dirs += [Path(p) for p in env.split(os.pathsep) if p]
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
    def __init__(self, dirs: Iterable[Path | str] | None = None) -> None:
        self.dirs = catalog_path(list(dirs or []))
        self._cache: dict[str, ObjectModel] = {}

    @property
    def user_dir(self) -> Path:
        """Where new objects are written: the first search-path folder."""
        return self.dirs[0]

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
