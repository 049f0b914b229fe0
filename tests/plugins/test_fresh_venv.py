"""A generated primitive plugin, end to end through the CLI in a brand-new virtual environment:
`plugins new`, `plugins install`, `plan`, `simulate`, `validate --trials 2`, and the generated
package's own tests.

The venv is created here (`python -m venv`, its own pip and site-packages); one `.pth` line
makes the project's environment (vftwin and its dependencies) importable from it, so nothing
heavy is reinstalled. The plugin is installed into the new venv only, by `vftwin plugins
install`, and never reaches the project's venv: the other tests cannot see it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

NAME = "double_slide"


def _run(python: Path, *args: str, cwd: Path, plugins: str | None = None,
         timeout: float = 300) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("VFTWIN_PLUGINS", "PYTHONPATH")}
    if plugins is not None:
        env["VFTWIN_PLUGINS"] = plugins
    return subprocess.run([str(python), *args], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=timeout)


@pytest.fixture(scope="module")
def fresh(tmp_path_factory) -> tuple[Path, Path]:
    """(python of a new venv that sees the project's packages, a work folder)."""
    root = tmp_path_factory.mktemp("fresh")
    venv = root / "venv"
    r = subprocess.run([sys.executable, "-m", "venv", str(venv)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    py = venv / "bin" / "python"
    site = _run(py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])",
                cwd=root).stdout.strip()
    host = sysconfig.get_paths()["purelib"]
    (Path(site) / "zz_vftwin_host.pth").write_text(f"import site; site.addsitedir({host!r})\n")
    return py, root


def test_new_install_plan_simulate_validate(fresh) -> None:
    py, root = fresh
    cli = ("-m", "vftwin.cli.main")
    r = _run(py, *cli, "plugins", "new", NAME, "--kind", "primitive", "--dir", str(root),
             "--json", cwd=root)
    assert r.returncode == 0, r.stderr
    made = json.loads(r.stdout)
    pkg = Path(made["path"])
    assert sorted(made["files"]) == ["README.md", "pyproject.toml", "tests/test_plugin.py",
                                     "vftwin_double_slide/__init__.py"]

    # not installed yet: unknown to vftwin in this venv
    r = _run(py, *cli, "plugins", "list", "--json", cwd=root)
    assert NAME not in {p["name"] for p in json.loads(r.stdout)["plugins"]}

    r = _run(py, *cli, "plugins", "install", str(pkg), "--json", cwd=root)
    assert r.returncode == 0, r.stderr
    inst = json.loads(r.stdout)
    assert inst["environment"] == str(py.parent.parent)
    assert {(x["kind"], x["name"]) for x in inst["registered"]} == {("primitive", NAME),
                                                                    ("executor", NAME)}

    # listed at once, with its twin executor and where both come from
    r = _run(py, *cli, "plugins", "list", "--json", cwd=root)
    rows = {(p["kind"], p["name"]): p for p in json.loads(r.stdout)["plugins"]}
    prim = rows[("primitive", NAME)]
    assert prim["source"].startswith("vftwin-double-slide 0.1.0") and prim["executor"] is True
    assert prim["executor_source"].startswith("vftwin-double-slide 0.1.0")
    assert rows[("heuristic", "unfold")]["admissible"] is False  # a family unfold does not know

    plan = root / "plan.json"
    r = _run(py, *cli, "plan", "square_prism/3", "-o", str(plan), cwd=root)
    assert r.returncode == 0, r.stderr
    assert "unfold may not be admissible here" in r.stderr
    doc = json.loads(plan.read_text())
    assert NAME in [s["primitive"] for s in doc["steps"]]
    assert doc["stats"]["primitive_sources"][NAME].startswith("vftwin-double-slide")
    assert doc["stats"]["heuristic_admissible"] is False

    r = _run(py, *cli, "simulate", str(plan), "--json", cwd=root)
    assert r.returncode in (0, 1), r.stderr
    res = json.loads(r.stdout)
    assert not res["dropped"] and res["executed_steps"] == res["n_steps"] == len(doc["steps"])
    assert NAME in [s["primitive"] for s in res["steps"]]

    r = _run(py, *cli, "validate", "square_prism/3", "--trials", "2", "--workers", "1",
             "--out", str(root / "campaign"), "--json", cwd=root)
    assert r.returncode in (0, 1), r.stderr
    trials = [json.loads(x) for x in (root / "campaign" / "trials.jsonl").read_text().split("\n")
              if x.strip()]
    assert len(trials) == 2 and all(t["status"] == "ok" for t in trials), trials
    saved = json.loads(next((root / "campaign").rglob("square_prism*3*.json")).read_text())
    assert NAME in [s["primitive"] for s in saved["steps"]]

    # the generated package's own tests pass as generated
    r = _run(py, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests", cwd=pkg)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "2 passed" in r.stdout


def test_the_project_venv_never_sees_it() -> None:
    r = subprocess.run([sys.executable, "-c",
                        "from importlib import metadata; "
                        "print([d.metadata['Name'] for d in metadata.distributions()])"],
                       capture_output=True, text=True)
    assert "vftwin-double-slide" not in r.stdout
