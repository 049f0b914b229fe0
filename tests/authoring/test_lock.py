"""No lost update: two processes editing one object at once keep both edits.

Two processes, started together, each add 20 regions of their own to the same object and
try 20 regions of the same names. Every `regions add` is a locked read-modify-write, so all
40 own regions are there afterwards, and each shared name was added once and refused once.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
N = 20

WORKER = textwrap.dedent("""
    import json, sys, time
    from pathlib import Path
    from vftwin.cli.main import main

    tag, cat, gate = sys.argv[1], sys.argv[2], Path(sys.argv[3])
    (gate / f"ready_{tag}").touch()
    while len(list(gate.glob("ready_*"))) < 2:  # start together
        time.sleep(0.001)
    rect = ["--face", "1", "--rect", "-0.005", "-0.005", "0.005", "0.005", "--catalog", cat]
    codes = {}
    for k in range(int(sys.argv[4])):
        codes[f"{tag}{k}"] = main(["regions", "add", "square_prism", f"{tag}{k}", *rect])
        codes[f"same{k}"] = main(["regions", "add", "square_prism", f"same{k}", *rect])
    print("RESULT " + json.dumps(codes))
""")


def test_two_processes_adding_regions_lose_nothing(tmp_path: Path) -> None:
    cat = tmp_path / "catalog"
    folder = cat / "square_prism"
    folder.mkdir(parents=True)
    spec = json.loads((ROOT / "objects" / "square_prism" / "object.json").read_text())
    spec.pop("preview")  # no picture to render on every edit: the test stays fast
    (folder / "object.json").write_text(json.dumps(spec, indent=1))
    shutil.copy(ROOT / "objects" / "square_prism" / "mesh.obj", folder / "mesh.obj")
    gate = tmp_path / "gate"
    gate.mkdir()
    env = {**os.environ, "VFTWIN_PLUGINS": "none"}
    procs = [subprocess.Popen([sys.executable, "-c", WORKER, tag, str(cat), str(gate), str(N)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                              cwd=ROOT) for tag in ("a", "b")]
    results = []
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        assert "Traceback" not in err and "internal error" not in err, err
        line = next(x for x in out.splitlines() if x.startswith("RESULT "))
        results.append(json.loads(line[len("RESULT "):]))
    a, b = results
    final = json.loads((folder / "object.json").read_text())["regions"]
    own = [f"{t}{k}" for t in "ab" for k in range(N)]
    assert all(r[n] == 0 for r in results for n in r if not n.startswith("same"))
    missing = [n for n in own if n not in final]
    assert not missing, f"lost updates: {missing}"
    for k in range(N):  # the same name: one process added it, the other was refused
        assert sorted([a[f"same{k}"], b[f"same{k}"]]) == [0, 2], (k, a[f"same{k}"], b[f"same{k}"])
        assert f"same{k}" in final
    assert set(final) == set(spec["regions"]) | set(own) | {f"same{k}" for k in range(N)}
    assert not list(folder.glob(".*")) and not list(cat.glob(".*"))  # no lock or temp files
