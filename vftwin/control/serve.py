"""`vftwin serve`: the re-planning controller as a long-running HTTP process for a robot driver.

`vftwin next` pays the start-up (imports, the grasp space, the plan caches) on every call; a
driver that asks once per primitive can instead keep one server running and POST each
measured state to it. The server holds one `Controller` (built, caches warm, before it
listens) and answers exactly what `vftwin next --memory FILE` would on the same inputs:

    POST /next    body: a measured state (the JSON of `vftwin next --state`)
                  200: the decision, the object `vftwin next` prints
    POST /reset   forget the run (the memory), as deleting `--memory FILE` does; 200
    GET  /health  200: {"ok": true, "task": ...}

Every body goes through the readers of the files (vftwin/storage.py: the size limit,
UTF-8, duplicate keys, NaN literals, nesting; then the measured-state schema and
`check_plausible` in the controller). A bad request gets a 4xx and `{"error": "<the one
line vftwin next prints after 'error: '>"}`; the memory is left as it was and the server
keeps serving. With `memory` (a file) every request is one locked load -> decide -> save of
that file, so `vftwin next --memory FILE` and the server can take turns on one run;
without it the memory lives in the process. Requests are answered one at a time (one
controller, one run). Binds to 127.0.0.1 by default. SIGINT/SIGTERM: the request under way
finishes, then the server closes.
"""

from __future__ import annotations

import copy
import json
import threading
from collections.abc import Callable
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from vftwin.control.controller import Controller, memory_lock
from vftwin.errors import InfeasibleError, VftwinError
from vftwin.storage import max_file_bytes, read_json_text, read_stream_limited

BODY_WHERE = "measured state in the request body"
REQUEST_TIMEOUT_S = 30.0  # a client that stops sending mid-request is dropped after this


class NextService:
    """The controller behind the server: one decision at a time, memory in the process or
    in `memory` (a file, as `vftwin next --memory`)."""

    def __init__(self, controller: Controller, memory: Path | None = None) -> None:
        self.controller = controller
        self.memory_file = memory
        self._fresh = copy.deepcopy(controller.memory)  # a new run's memory (the plan seeded)
        self._lock = threading.Lock()

    def next(self, measured: Any) -> dict[str, Any]:
        ctl = self.controller
        with self._lock:
            if self.memory_file is None:
                before = copy.deepcopy(ctl.memory)
                try:
                    return ctl.next(measured).to_json()
                except BaseException:
                    ctl.memory = before  # a bad request leaves the run as it was
                    raise
            with memory_lock(self.memory_file):  # what `vftwin next --memory` does
                ctl.memory = copy.deepcopy(self._fresh)
                if self.memory_file.exists():
                    ctl.load_memory(self.memory_file)
                decision = ctl.next(measured)
                ctl.save_memory(self.memory_file)
                return decision.to_json()

    def reset(self) -> dict[str, Any]:
        with self._lock:
            self.controller.memory = copy.deepcopy(self._fresh)
            if self.memory_file is not None:
                with memory_lock(self.memory_file):
                    self.memory_file.unlink(missing_ok=True)
            return {"reset": True, "task": self.controller.task.id}

    def health(self) -> dict[str, Any]:
        return {"ok": True, "task": self.controller.task.id}


class _Body:
    """The request body as a stream of at most Content-Length bytes (for
    `read_stream_limited`, the reader of stdin, which enforces the size limit)."""

    def __init__(self, rfile: Any, length: int) -> None:
        self._rfile, self._left = rfile, length

    def read(self, n: int = -1) -> bytes:
        n = self._left if n < 0 else min(n, self._left)
        data = self._rfile.read(n) if n > 0 else b""
        self._left -= len(data)
        return data


def _json_default(o: Any) -> Any:
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def _status(e: VftwinError) -> HTTPStatus:
    if isinstance(e, InfeasibleError):
        return HTTPStatus.UNPROCESSABLE_ENTITY
    return HTTPStatus.BAD_REQUEST


def make_handler(service: NextService) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        server_version = "vftwin-serve/1"
        timeout = REQUEST_TIMEOUT_S
        protocol_version = "HTTP/1.1"  # keep-alive: a driver reuses one connection

        def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
            pass  # quiet: a driver at 30 Hz would fill stderr

        def _send(self, status: HTTPStatus, obj: Any) -> None:
            body = (json.dumps(obj, default=_json_default) + "\n").encode()
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(body)))
            if self.close_connection:
                self.send_header("Connection", "close")
            self.end_headers()
            self.wfile.write(body)

        def _error(self, status: HTTPStatus, message: str) -> None:
            self._send(status, {"error": " ".join(message.split())})

        def do_GET(self) -> None:  # noqa: N802
            if self.path == "/health":
                self._send(HTTPStatus.OK, service.health())
            elif self.path in ("/next", "/reset"):
                self._error(HTTPStatus.METHOD_NOT_ALLOWED, f"{self.path} takes POST")
            else:
                self._error(HTTPStatus.NOT_FOUND, f"no such path {self.path!r}: POST /next, "
                            "POST /reset or GET /health")

        def do_POST(self) -> None:  # noqa: N802
            if self.headers.get("Transfer-Encoding"):
                self.close_connection = True
                self._error(HTTPStatus.LENGTH_REQUIRED, "send the body with a Content-Length "
                            "(not chunked)")
                return
            try:
                length = int(self.headers.get("Content-Length", "0"))  # none: no body
                if length < 0:
                    raise ValueError
            except ValueError:
                self.close_connection = True
                self._error(HTTPStatus.BAD_REQUEST, "Content-Length is not a byte count: "
                            f"{self.headers.get('Content-Length')!r}")
                return
            if length > max_file_bytes():
                self.close_connection = True  # the rest of the body is not read
            try:
                data = read_stream_limited(_Body(self.rfile, length), "the measured state",
                                           BODY_WHERE)
            except VftwinError as e:  # over the size limit of the files
                self._error(HTTPStatus.REQUEST_ENTITY_TOO_LARGE, str(e))
                return
            try:
                if self.path == "/next":
                    measured = read_json_text(data, "the measured state", BODY_WHERE)
                    self._send(HTTPStatus.OK, service.next(measured))
                elif self.path == "/reset":
                    self._send(HTTPStatus.OK, service.reset())
                elif self.path == "/health":
                    self._error(HTTPStatus.METHOD_NOT_ALLOWED, "/health takes GET")
                else:
                    self._error(HTTPStatus.NOT_FOUND, f"no such path {self.path!r}: POST "
                                "/next, POST /reset or GET /health")
            except VftwinError as e:
                self._error(_status(e), str(e))
            except Exception as e:  # a bug: one line, 500, and the server goes on
                self._error(HTTPStatus.INTERNAL_SERVER_ERROR,
                            f"internal error {type(e).__name__}: {e}")

    return Handler


class Server(ThreadingHTTPServer):
    """Threads per connection; `server_close()` ends idle keep-alive connections and waits
    for the request under way."""

    daemon_threads = False
    block_on_close = True

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self._open: set[Any] = set()
        self._open_lock = threading.Lock()
        super().__init__(*args, **kwargs)

    def process_request(self, request: Any, client_address: Any) -> None:
        with self._open_lock:
            self._open.add(request)
        super().process_request(request, client_address)

    def shutdown_request(self, request: Any) -> None:
        with self._open_lock:
            self._open.discard(request)
        super().shutdown_request(request)

    def server_close(self) -> None:
        import socket

        with self._open_lock:
            conns = list(self._open)
        for c in conns:  # a handler waiting for a next request reads end-of-file and ends
            try:
                c.shutdown(socket.SHUT_RD)
            except OSError:
                pass
        super().server_close()


def make_server(service: NextService, host: str = "127.0.0.1", port: int = 0) -> Server:
    """A bound server (port 0: a free one; `server.server_address[1]` says which)."""
    return Server((host, port), make_handler(service))


def serve_until_signal(server: Server, on_ready: Callable[[str], None]) -> None:
    """Serve until SIGINT or SIGTERM, then finish the request under way and close."""
    import signal

    def stop(signum: int, frame: Any) -> None:
        # shutdown() waits for serve_forever() to return: from another thread
        threading.Thread(target=server.shutdown, daemon=True).start()

    old = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        host, port = server.server_address[:2]
        on_ready(f"http://{host}:{port}")
        server.serve_forever(poll_interval=0.2)
    finally:
        server.server_close()
        for s, h in old.items():
            signal.signal(s, h)
