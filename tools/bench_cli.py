"""Wall times of the CLI beside `python -c "import numpy"`, in one run, and `vftwin serve`'s
latency per `next` request beside `vftwin next` as a process.

    python tools/bench_cli.py [--repeat 5] [--requests 20] [--no-serve] [--json]
                              [--baseline CHECKOUT]

`--baseline CHECKOUT` times another checkout's CLI too (e.g. `git worktree add /tmp/base
COMMIT`), in the same run: its commands are interleaved with this one's, with PYTHONPATH set
to CHECKOUT, and its rows carry a "(baseline)" suffix, divided by the same `import numpy`.

Every command runs --repeat times, the commands interleaved (one round of each, then the next
round) so that a change in the machine's load hits all alike; the median of each is divided by
the median of `import numpy`. Targets (issue 30): `vftwin --help` within 2x, `vftwin plan` of
a one-action task within 3x. PYTHONDONTWRITEBYTECODE is removed from the children's
environment and every command runs once before timing, so bytecode is cached as in any
installed copy. `serve`: one server (`vftwin serve TASK --port 0`), then per request POST
/reset and a timed POST /next of the same measured state, which is what a fresh `vftwin next`
process without --memory answers (a first decision: it plans).
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import urlsplit

ROOT = Path(__file__).resolve().parents[1]
STATE = ROOT / "tests" / "control" / "data" / "square_prism_2_measured.json"
NEXT_TASK = "square_prism/2"
ONE_ACTION = ["rectangular_prism_small/3", "--model", "reference"]  # a 1-step plan
TARGETS = {"vftwin --help": 2.0, "vftwin plan (1 action)": 3.0}


def vftwin() -> list[str]:
    exe = shutil.which("vftwin")
    return [exe] if exe else [sys.executable, "-m", "vftwin"]


def commands() -> dict[str, list[str]]:
    v = vftwin()
    return {
        "import numpy": [sys.executable, "-c", "import numpy"],
        "vftwin --help": [*v, "--help"],
        "vftwin plan (1 action)": [*v, "plan", *ONE_ACTION, "--json"],
        "vftwin plan rectangular_prism_large/4": [*v, "plan", "rectangular_prism_large/4",
                                                  "--json"],
        "vftwin next (a process)": [*v, "next", NEXT_TASK, "--state", str(STATE)],
    }


def child_env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def run_once(cmd: list[str], env: dict[str, str]) -> float:
    """Wall time of one command, run from the folder its PYTHONPATH names (`python -m`
    puts the working folder first on sys.path: run from this checkout, a baseline's
    `python -m vftwin` would import this checkout's code)."""
    cwd = (env.get("PYTHONPATH") or str(ROOT)).split(os.pathsep)[0] or str(ROOT)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                       cwd=cwd)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.decode().strip()}")
    return dt


BASELINE = " (baseline)"


def runs(baseline: Path | None) -> dict[str, tuple[list[str], dict[str, str]]]:
    """Row name -> command and its environment: this checkout's, then (with `baseline`)
    the other checkout's vftwin commands."""
    env = child_env()
    out = {name: (cmd, env) for name, cmd in commands().items()}
    if baseline is not None:
        other = dict(env, PYTHONPATH=str(baseline.resolve()))
        out |= {name + BASELINE: (cmd, other) for name, cmd in commands().items()
                if name.startswith("vftwin")}
    return out


def time_commands(repeat: int, baseline: Path | None = None) -> dict[str, list[float]]:
    cmds = runs(baseline)
    for cmd, env in cmds.values():  # warm-up: bytecode, disk caches
        run_once(cmd, env)
    times: dict[str, list[float]] = {name: [] for name in cmds}
    for _ in range(repeat):
        for name, (cmd, env) in cmds.items():
            times[name].append(run_once(cmd, env))
    return times


def serve_latency(requests: int) -> list[float]:
    proc = subprocess.Popen([*vftwin(), "serve", NEXT_TASK, "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=child_env())
    try:
        assert proc.stdout is not None
        url = urlsplit(proc.stdout.readline().strip())
        if not url.port:
            raise SystemExit(f"vftwin serve did not start: {proc.stderr.read()}")
        conn = http.client.HTTPConnection(url.hostname, url.port, timeout=120)
        body = STATE.read_bytes()

        def post(path: str, data: bytes = b"") -> dict:
            conn.request("POST", path, body=data)
            r = conn.getresponse()
            out = json.loads(r.read())
            if r.status != 200:
                raise SystemExit(f"POST {path}: {r.status} {out}")
            return out

        out = []
        for _ in range(requests + 1):  # the first one warms the caches: not counted
            post("/reset")
            t0 = time.perf_counter()
            post("/next", body)
            out.append(time.perf_counter() - t0)
        conn.close()
        return out[1:]
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs of each command (median)")
    ap.add_argument("--requests", type=int, default=20, help="timed serve requests")
    ap.add_argument("--no-serve", action="store_true",
                    help="skip serve (e.g. timing a checkout that has no `vftwin serve`)")
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    ap.add_argument("--baseline", type=Path, metavar="CHECKOUT",
                    help="also time this checkout's CLI in the same run (rows '(baseline)')")
    a = ap.parse_args()
    if a.baseline is not None and not (a.baseline / "vftwin" / "cli" / "main.py").is_file():
        raise SystemExit(f"--baseline {a.baseline}: not a vftwin checkout")
    times = time_commands(a.repeat, a.baseline)
    base = statistics.median(times["import numpy"])
    rows = {name: {"median_s": round(statistics.median(ts), 4), "worst_s": round(max(ts), 4),
                   "ratio": round(statistics.median(ts) / base, 2)}
            for name, ts in times.items()}
    for name, limit in TARGETS.items():
        for row in (name, name + BASELINE):
            if row in rows:
                rows[row]["target"] = limit
                rows[row]["met"] = rows[row]["ratio"] <= limit
    if not a.no_serve:
        lat = serve_latency(a.requests)
        rows["serve: POST /next"] = {"median_s": round(statistics.median(lat), 4),
                                     "worst_s": round(max(lat), 4),
                                     "ratio": round(statistics.median(lat) / base, 2)}
    doc = {"repeat": a.repeat, "requests": a.requests,
           "baseline": None if a.baseline is None else str(a.baseline),
           "load_average": list(os.getloadavg()), "cpus": os.cpu_count(), "rows": rows}
    if a.json:
        print(json.dumps(doc, indent=1))
        return 0
    print(f"median of {a.repeat} (serve: of {a.requests} requests); load average "
          f"{doc['load_average'][0]:.2f} on {doc['cpus']} CPUs")
    print(f"{'':50} {'median s':>9} {'worst s':>8} {'x numpy':>8}  target")
    for name, r in rows.items():
        tgt = (f"<= {r['target']:g}x {'met' if r['met'] else 'NOT met'}" if "target" in r
               else "")
        print(f"{name:50} {r['median_s']:9.3f} {r['worst_s']:8.3f} {r['ratio']:8.2f}  {tgt}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
