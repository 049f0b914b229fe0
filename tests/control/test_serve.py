"""`vftwin serve`: a real server process on a free port answers what `vftwin next --memory`
answers as a process on the same inputs; bad requests get a 4xx and the one line `next`
prints, and the server keeps serving; SIGTERM stops it cleanly."""

from __future__ import annotations

import http.client
import io
import json
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import pytest

from .test_controller import measured_from

TASK = "square_prism/2"
STATE = Path(__file__).parent / "data" / "square_prism_2_measured.json"
LIMIT_MB = 0.5  # the size limit of files (and requests) in these tests
TIMING = {"planning_time_s", "time_s", "wall_time_s"}  # differ between runs


class Client:
    def __init__(self, url: str) -> None:
        u = urlsplit(url)
        assert u.hostname == "127.0.0.1"
        self.conn = http.client.HTTPConnection(u.hostname, u.port, timeout=60)

    def request(self, method: str, path: str, body: bytes | None = None,
                headers: dict[str, str] | None = None) -> tuple[int, Any]:
        self.conn.request(method, path, body=body, headers=headers or {})
        r = self.conn.getresponse()
        raw = r.read()
        assert r.getheader("Content-Type") == "application/json"
        return r.status, json.loads(raw)


@pytest.fixture(scope="module")
def server() -> Iterator[tuple[str, subprocess.Popen[str]]]:
    env = {**os.environ, "VFTWIN_MAX_FILE_MB": str(LIMIT_MB)}
    proc = subprocess.Popen([sys.executable, "-m", "vftwin", "serve", TASK, "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    assert proc.stdout is not None and proc.stderr is not None
    url = proc.stdout.readline().strip()  # printed once the controller is built and bound
    assert url.startswith("http://127.0.0.1:"), proc.stderr.read()
    yield url, proc
    if proc.poll() is None:
        proc.kill()
        proc.wait()


def strip_timing(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: strip_timing(v) for k, v in obj.items() if k not in TIMING}
    if isinstance(obj, list):
        return [strip_timing(v) for v in obj]
    return obj


def next_process(args: list[str]) -> tuple[int, str, str]:
    env = {**os.environ, "VFTWIN_MAX_FILE_MB": str(LIMIT_MB)}
    r = subprocess.run([sys.executable, "-m", "vftwin", "next", TASK, *args],
                       capture_output=True, env=env, timeout=120)
    return r.returncode, r.stdout.decode(), r.stderr.decode()


def states(plan_doc: dict[str, Any]) -> list[dict[str, Any]]:
    """A short run: the start grasp, the first step as planned, then the object on the faces
    the plan's rotation leaves it on, not the predicted ones (a re-plan: mid-plan on the
    predicted faces the controller follows its plan, follow_plan)."""
    steps = plan_doc["steps"]
    rot = next(s for s in steps if s["primitive"].startswith("rotate"))
    return [measured_from(plan_doc, plan_doc["start"]),
            measured_from(plan_doc, steps[0]["after"]),
            measured_from(plan_doc, rot["after"])]


def test_answers_are_next_processes_answers(server: tuple[str, Any], plan_doc: dict[str, Any],
                                            tmp_path: Path) -> None:
    url, _ = server
    c = Client(url)
    assert c.request("POST", "/reset") == (200, {"reset": True, "task": TASK})
    memory = tmp_path / "memory.json"
    for i, st in enumerate(states(plan_doc)):
        f = tmp_path / f"state{i}.json"
        f.write_text(json.dumps(st))
        code, out, err = next_process(["--state", str(f), "--memory", str(memory)])
        assert code == 0, err
        status, got = c.request("POST", "/next", f.read_bytes())
        assert status == 200
        assert strip_timing(got) == strip_timing(json.loads(out)), f"request {i}"
    assert got["decision"]["replanned"] is True  # the last one re-planned, in both


def bad_requests() -> list[tuple[str, bytes]]:
    good = json.loads(STATE.read_text())
    wrong_face = json.loads(STATE.read_text())
    wrong_face["fingers"]["left"]["face"] = "99"
    nan = STATE.read_text().replace('"normal_force": ', '"normal_force": NaN, "x": ', 1)
    return [
        ("not JSON", b'{"fingers": '),
        ("not UTF-8", b'{"fingers": "\xff"}'),
        ("no fingers", json.dumps({k: v for k, v in good.items() if k != "fingers"}).encode()),
        ("a face the object lacks", json.dumps(wrong_face).encode()),
        ("NaN", nan.encode()),
        ("over the size limit", b" " * int(LIMIT_MB * 2**20 + 10) + b"{}"),
    ]


@pytest.mark.parametrize("what,body", bad_requests(), ids=[w for w, _ in bad_requests()])
def test_a_bad_state_gets_4xx_and_nexts_line(server: tuple[str, Any], what: str, body: bytes,
                                             cli: Any, monkeypatch: pytest.MonkeyPatch
                                             ) -> None:
    from vftwin.cli.control_cmds import STDIN_WHERE
    from vftwin.control.serve import BODY_WHERE

    url, _ = server
    status, got = Client(url).request("POST", "/next", body)
    assert status in (400, 413, 422), what
    assert set(got) == {"error"} and "\n" not in got["error"], got
    # `vftwin next` (in-process) with the same bytes on stdin
    monkeypatch.setenv("VFTWIN_MAX_FILE_MB", str(LIMIT_MB))
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(body), encoding="utf-8"))
    code, out, err = cli("next", TASK, "--state", "-")
    assert code == 2 and out == ""
    assert err == "error: " + got["error"].replace(BODY_WHERE, STDIN_WHERE) + "\n", what
    if what == "over the size limit":
        assert status == 413


def test_the_server_keeps_serving_after_errors(server: tuple[str, Any]) -> None:
    url, proc = server
    c = Client(url)
    c.request("POST", "/reset")
    _, first = c.request("POST", "/next", STATE.read_bytes())
    c.request("POST", "/reset")
    assert c.request("POST", "/next", b"[1, 2")[0] == 400  # on the same connection
    assert c.request("POST", "/next", b'{"fingers": {}}')[0] == 400
    assert c.request("GET", "/next")[0] == 405
    assert c.request("GET", "/nope")[0] == 404
    assert c.request("POST", "/next", b"{}", {"Content-Length": "x"})[0] == 400
    c = Client(url)  # the bad Content-Length closed that connection
    status, again = c.request("POST", "/next", STATE.read_bytes())
    # the errors left the run as it was: the same first decision
    assert status == 200 and strip_timing(again) == strip_timing(first)
    assert c.request("GET", "/health") == (200, {"ok": True, "task": TASK})
    assert proc.poll() is None


def test_sigterm_stops_it_cleanly(server: tuple[str, Any]) -> None:
    url, proc = server
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 0
    assert "stopped" in proc.stderr.read()


def test_memory_file_is_shared_with_next(plan_doc: dict[str, Any], tmp_path: Path,
                                         cli: Any) -> None:
    """With --memory the server and `vftwin next --memory` take turns on one run."""
    from vftwin.control.controller import Controller
    from vftwin.control.serve import NextService

    run = states(plan_doc)
    alone = NextService(Controller(TASK))
    expected = [strip_timing(alone.next(s)) for s in run]
    memory = tmp_path / "memory.json"
    shared = NextService(Controller(TASK), memory)
    got = [strip_timing(shared.next(run[0]))]
    f = tmp_path / "state1.json"
    f.write_text(json.dumps(run[1]))
    code, out, err = cli("next", TASK, "--state", f, "--memory", memory)
    assert code == 0, err
    got.append(strip_timing(json.loads(out)))
    got.append(strip_timing(shared.next(run[2])))
    assert got == expected
    shared.reset()
    assert not memory.exists()


def test_the_port_in_use_is_one_line(capsys: Any) -> None:
    import socket

    from vftwin.cli.main import main

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert main(["serve", TASK, "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: cannot listen on 127.0.0.1:{port}") and err.count("\n") == 1


def test_the_server_module_imports_no_pybullet() -> None:
    r = subprocess.run([sys.executable, "-c", "import sys, vftwin.control.serve; "
                        "print('pybullet' in sys.modules)"], capture_output=True, text=True,
                       check=True)
    assert r.stdout.strip() == "False"



def test_an_idle_connection_does_not_hold_up_the_stop() -> None:
    import threading
    import time

    from vftwin.control.controller import Controller
    from vftwin.control.serve import NextService, make_server

    server = make_server(NextService(Controller(TASK)))
    t = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05})
    t.start()
    c = Client(f"http://127.0.0.1:{server.server_address[1]}")
    assert c.request("GET", "/health")[0] == 200  # the connection stays open (keep-alive)
    t0 = time.perf_counter()
    server.shutdown()
    server.server_close()
    t.join()
    assert time.perf_counter() - t0 < 5
