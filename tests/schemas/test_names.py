"""Names confined to catalogs: every command taking an object name or a task id refuses a path.

An object `x` exists outside every catalog; each traversal spelling of it must be refused
with exit 2 and one line naming the allowed characters, and nothing outside may change.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from tests.schemas.conftest import SHIPPED, snapshot
from vftwin.schemas.base import NAME_CHARS


@pytest.fixture
def outside(tmp_path: Path) -> Path:
    """A valid object `x` in a folder that is no catalog."""
    folder = tmp_path / "outside" / "x"
    folder.mkdir(parents=True)
    spec = json.loads((SHIPPED / "square_prism" / "object.json").read_text())
    spec["name"] = "x"
    spec.pop("preview")
    (folder / "object.json").write_text(json.dumps(spec, indent=1))
    shutil.copy(SHIPPED / "square_prism" / "mesh.obj", folder / "mesh.obj")
    return folder


def spellings(outside: Path, catalog: Path) -> list[str]:
    rel = Path("..") / "outside" / "x"  # relative to the catalog folder
    return ["../outside/x", str(outside), str(catalog / rel), "..", ".", "x/../x", "X",
            "sq\u00fcare", "a" * 65, ""]


COMMANDS = {  # command line with {o} the object name, {t} a task id
    "objects show": ["objects", "show", "{o}"],
    "objects render": ["objects", "render", "{o}", "-o", "{tmp}/r.png"],
    "objects new": ["objects", "new", "{o}", "--box", "0.02", "0.02", "0.05"],
    "regions add": ["regions", "add", "{o}", "r9", "--face", "1", "--rect", "-0.005",
                    "-0.005", "0.005", "0.005"],
    "regions list": ["regions", "list", "{o}"],
    "regions remove": ["regions", "remove", "{o}", "goal1_f1"],
    "tasks add": ["tasks", "add", "{o}", "t9", "--left-face", "4", "--distal", "0,1,0",
                  "--d-left", "0.1", "--d-right", "0.1", "--goal", "goal1_f1"],
    "tasks list": ["tasks", "list", "{o}"],
    "plan": ["plan", "{t}"],
    "validate": ["validate", "{t}", "--out", "{tmp}/campaign"],
    "demo": ["demo", "--task", "{t}", "--out", "{tmp}/demo", "--json"],  # no progress line
}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_names_are_never_paths(command: str, cli, catalog: Path, outside: Path,
                               tmp_path: Path) -> None:
    before = snapshot(outside.parent)
    takes_task = "{t}" in " ".join(COMMANDS[command])
    names = spellings(outside, catalog)
    ids = [f"{n}/1" for n in names] + ["square_prism/../../outside/x", "square_prism/..",
                                       "square_prism/1/2", "square_prism/"]
    for name in ids if takes_task else names:
        argv = [a.format(o=name, t=name, tmp=tmp_path) for a in COMMANDS[command]]
        code, out, err = cli(*argv, "--catalog", catalog)
        lines = err.strip().splitlines()
        assert code == 2, (argv, out, err)
        assert len(lines) == 1 and lines[0].startswith("error: "), (argv, err)
        assert "is not a name" in err or "must look like OBJECT/TASK" in err, (argv, err)
        if "is not a name" in err:
            assert "letters, digits, '_' and '-'" in err, err
    assert snapshot(outside.parent) == before
    assert not (tmp_path / "campaign").exists() and not (tmp_path / "demo").exists()


def test_the_message_names_the_allowed_characters(cli, catalog: Path, outside: Path) -> None:
    code, _, err = cli("objects", "show", "../outside/x", "--catalog", catalog)
    assert code == 2
    assert f"object name '../outside/x' is not a name: use {NAME_CHARS}" in err
    assert "--catalog" in err  # where paths go instead


def test_a_catalog_given_by_path_still_works(cli, outside: Path) -> None:
    code, out, err = cli("objects", "show", "x", "--catalog", outside.parent, "--json")
    assert code == 0, err
    assert json.loads(out)["name"] == "x"


def test_an_object_json_naming_another_object_is_refused(cli, catalog: Path) -> None:
    """A folder whose object.json names another object does not list that object twice."""
    shutil.copytree(catalog / "square_prism", catalog / "copy_of_prism")
    code, _, err = cli("objects", "show", "copy_of_prism", "--catalog", catalog)
    assert code == 2
    assert "name: expected the folder's name 'copy_of_prism', got 'square_prism'" in err
