"""The four kinds of view written once per session from real plans, a real trial and a real
campaign, and a headless Chromium to open them in.

The browser is Debian's `chromium` driven through its own `chromedriver` (never a downloaded
one); `./dev test` installs both. Without them the browser tests are skipped, naming why, unless
VFTWIN_REQUIRE_BROWSER is set (CI sets it): then they fail.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]


def cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """`vftwin ARGS` in a subprocess of this Python (the project's environment)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    return subprocess.run([sys.executable, "-m", "vftwin.cli.main", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
PLAN_TASK = "hexagonal_prism_tall/2"  # 4 steps, plans in well under a second, keeps the object
DROP_TASK = "hexagonal_prism_short/3"  # 12 steps
SLIPPERY = {"pad_mu_high": 0.15, "mass_scale": 3.0}  # the twin drops the object with these


def _no_browser(reason: str) -> None:
    if os.environ.get("VFTWIN_REQUIRE_BROWSER"):
        pytest.fail(f"{reason} (VFTWIN_REQUIRE_BROWSER is set, so this is a failure)")
    pytest.skip(f"{reason}; `./dev test` installs Debian's chromium and chromium-driver")


def chrome(offline: bool = False) -> Any:
    """A headless Chromium; `offline` blocks every network request (CDP offline emulation and
    a proxy that does not exist)."""
    if not CHROMIUM.is_file() or not CHROMEDRIVER.is_file():
        _no_browser(f"no {CHROMIUM} or {CHROMEDRIVER}")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        _no_browser("selenium is not installed (it is in the dev extra)")
    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
              "--window-size=1300,1000", "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
              "--allow-file-access-from-files"):
        opts.add_argument(a)
    if offline:
        opts.add_argument("--proxy-server=http://127.0.0.1:9")
        opts.add_argument("--proxy-bypass-list=<-loopback>")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=opts)
    if offline:
        driver.execute_cdp_cmd("Network.enable", {})
        driver.execute_cdp_cmd("Network.emulateNetworkConditions", {
            "offline": True, "latency": 0, "downloadThroughput": 0, "uploadThroughput": 0})
    return driver


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    d = chrome()
    yield d
    d.quit()


@pytest.fixture(scope="session")
def screenshots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Where the browser tests save their screenshots (VFTWIN_SCREENSHOTS, else a temp dir)."""
    d = Path(os.environ.get("VFTWIN_SCREENSHOTS") or tmp_path_factory.mktemp("screens"))
    d.mkdir(parents=True, exist_ok=True)
    return d


@pytest.fixture(scope="session")
def views(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """kind -> HTML file, each written by `vftwin view` from real files."""
    d = tmp_path_factory.mktemp("views")
    out: dict[str, Path] = {}

    def run(*args: str) -> None:  # in this process: no interpreter start-up per command
        from vftwin.cli.main import main

        assert main(list(args)) == 0, args

    run("view", "square_prism", "-o", str(d / "object.html"))
    out["object"] = d / "object.html"
    # the paper's model: the plans these views were written for (DROP_TASK has no plan in
    # the physics model at pad friction 1.0)
    run("plan", PLAN_TASK, "-o", str(d / "plan.json"), "--model", "reference")
    run("view", str(d / "plan.json"), "-o", str(d / "plan.html"))
    out["plan"] = d / "plan.html"
    run("plan", DROP_TASK, "-o", str(d / "drop_plan.json"), "--model", "reference")
    from vftwin.twin.plan_check import check_plan
    from vftwin.twin.trial import run_trial

    plan = json.loads((d / "drop_plan.json").read_text())
    trial = run_trial(check_plan(plan), arm="floating", params=SLIPPERY)
    assert trial["dropped"], "the slippery, heavy trial was meant to drop the object"
    (d / "trial.json").write_text(json.dumps(trial))
    run("view", str(d / "trial.json"), "--plan", str(d / "drop_plan.json"), "-o",
        str(d / "trial.html"))
    out["trial"] = d / "trial.html"
    camp = d / "campaign"
    run("validate", PLAN_TASK, DROP_TASK, "--trials", "2", "--workers", "1", "--out", str(camp),
        "--model", "reference")
    run("view", str(camp), "-o", str(d / "campaign.html"))
    out["campaign"] = d / "campaign.html"
    return out
