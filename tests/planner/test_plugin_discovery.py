"""vftwin/plugin_discovery.py reads the same entry points importlib.metadata gives."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from vftwin import plugin_discovery as pd

GROUPS = ("vftwin", "vftwin.twin", "console_scripts", "pytest11")


def _dist(site: Path, folder: str, name: str, version: str, text: str) -> None:
    d = site / folder
    d.mkdir(parents=True)
    (d / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n\n")
    (d / "entry_points.txt").write_text(text)


def _as_tuples(eps: list[pd.FoundEntryPoint]) -> list[tuple]:
    return sorted((e.group, e.name, e.value, e.dist_name, e.dist_version) for e in eps)


def test_the_installed_entry_points_are_importlib_metadatas():
    """On this environment (every installed distribution), for groups that have entries."""
    mine, theirs = pd.entry_points(GROUPS), pd._from_importlib(GROUPS)
    assert theirs, "the environment has console scripts at least"
    assert _as_tuples(mine) == _as_tuples(theirs)


def test_plugin_folders_read_as_importlib_metadata_reads_them(tmp_path, monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    _dist(
        a,
        "fancy_plug-1.2.dist-info",
        "fancy-plug",
        "1.2",
        "# a comment\n[vftwin]\nfancy = fancy_plug.hooks\n"
        "extra = fancy_plug.more:Plugin.hooks [speed]\n\n[vftwin.twin]\n"
        "fancy = fancy_plug.twin\n[other]\nx = y\n",
    )
    # the same distribution again, later on sys.path: importlib.metadata takes the first
    _dist(b, "Fancy.Plug-0.9.dist-info", "Fancy.Plug", "0.9", "[vftwin]\nold = old.mod\n")
    _dist(b, "egg_style.egg-info", "egg-style", "3", "[vftwin]\negg = egg_mod:hooks\n")
    (b / "not_metadata.dist-info.txt").write_text("[vftwin]\nno = no\n")
    monkeypatch.setattr(sys, "path", [str(a), str(b), str(tmp_path / "missing")])
    mine = pd.entry_points(("vftwin", "vftwin.twin"))
    assert _as_tuples(mine) == _as_tuples(pd._from_importlib(("vftwin", "vftwin.twin")))
    assert {e.name for e in mine} == {"fancy", "extra", "egg"}
    assert {e.dist_name for e in mine} == {"fancy-plug", "egg-style"}


def test_an_entry_point_loads_its_attribute(tmp_path, monkeypatch):
    (tmp_path / "plugmod.py").write_text("class Plugin:\n    hooks = 42\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert pd.FoundEntryPoint("p", "plugmod:Plugin.hooks [x]", "vftwin").load() == 42
    assert pd.FoundEntryPoint("p", "plugmod", "vftwin").load().__name__ == "plugmod"
    with pytest.raises(ValueError, match="not module"):
        pd.FoundEntryPoint("p", "not a value", "vftwin").load()


def test_a_zip_on_the_path_asks_importlib_metadata(tmp_path, monkeypatch):
    z = tmp_path / "x.zip"
    z.write_bytes(b"PK\x05\x06" + b"\0" * 18)  # an empty zip archive
    monkeypatch.setattr(sys, "path", [str(z)])
    asked = []
    monkeypatch.setattr(pd, "_from_importlib", lambda g: asked.append(g) or [])
    assert pd.entry_points(("vftwin",)) == [] and asked == [("vftwin",)]
