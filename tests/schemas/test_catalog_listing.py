"""A corrupt object in a catalog no longer hides the good ones."""

from __future__ import annotations

import json
from pathlib import Path


def test_objects_list_names_the_broken_and_lists_the_good(cli, catalog: Path) -> None:
    (catalog / "broken_one").mkdir()
    (catalog / "broken_one" / "object.json").write_text('{"schema": "vftwin-object/1", "na')
    spec = json.loads((catalog / "square_prism" / "object.json").read_text())
    spec["name"] = "bad_mass"
    spec["mass"] = "heavy"
    (catalog / "bad_mass").mkdir()
    (catalog / "bad_mass" / "object.json").write_text(json.dumps(spec))
    code, out, err = cli("objects", "list", "--catalog", catalog, "--json")
    assert code == 0, err
    doc = json.loads(out)
    names = [o["name"] for o in doc["objects"]]
    assert "square_prism" in names and "hexagonal_prism_tall" in names  # ours and shipped
    assert names.count("square_prism") == 1
    broken = {b["name"]: b["error"] for b in doc["broken"]}
    assert set(broken) == {"broken_one", "bad_mass"}
    assert "not valid JSON" in broken["broken_one"]
    assert "mass: expected a finite number of kilograms" in broken["bad_mass"]
    assert err.count("warning: object ") == 2
    code, out, err = cli("objects", "list", "--catalog", catalog)  # the table too
    assert code == 0 and "square_prism" in out and "bad_mass" in err
    code, out, err = cli("tasks", "list", "--catalog", catalog, "--json")
    assert code == 0 and "square_prism/1" in [t["id"] for t in json.loads(out)["tasks"]]
    code, _, err = cli("objects", "show", "bad_mass", "--catalog", catalog)
    assert code == 2 and "bad_mass/object.json: mass:" in err
