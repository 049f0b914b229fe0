"""Run jobs in worker processes: a crash or a hang of one job is that job's error, not ours.

A job is a picklable module-level function and a payload dict; its result a dict. Both
pools (this one and ray_pool.py) give the same `JobResult`s for the same jobs, in finishing order.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any, Protocol

from vftwin.env_vars import environment

JobFn = Callable[[dict[str, Any]], dict[str, Any]]
# Single-threaded maths in workers: with one worker per core, BLAS threads only compete.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@dataclass(frozen=True)
class JobResult:
    job_id: str
    ok: bool
    value: dict[str, Any] | None = None
    error: str | None = None


class Pool(Protocol):
    """Where a campaign's jobs run: `LocalPool` here, `RayPool` in ray_pool.py."""

    def submit(self, job_id: str, fn: JobFn, payload: dict[str, Any]) -> None: ...

    def wait_one(self) -> JobResult:
        """Block until a submitted job finishes; its result."""
        ...

    @property
    def outstanding(self) -> int: ...

    def close(self) -> None: ...


def call_job(fn: JobFn, payload: dict[str, Any]) -> tuple[bool, Any, str | None]:
    """Run one job, turning a Python exception into an error message (runs in the worker)."""
    try:
        return True, fn(payload), None
    except Exception as e:
        return False, None, error_line(e)


def error_line(e: BaseException) -> str:
    """`Type: message (at file:line)`, the line being the last one in our own code if any."""
    tb = traceback.extract_tb(e.__traceback__)
    ours = [f for f in tb if "site-packages" not in f.filename and "/lib/python" not in f.filename]
    frame = (ours or tb)[-1] if tb else None
    where = f" (at {frame.filename}:{frame.lineno} in {frame.name})" if frame else ""
    return f"{type(e).__name__}: {e}{where}"


def _worker_main(conn: Connection) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    # stdout belongs to the parent (`--json` prints one object there); C libraries such as
    # PyBullet print banners with printf, so fd 1 itself goes to stderr.
    sys.stdout.flush()
    os.dup2(2, 1)
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        job_id, fn, payload = msg
        ok, value, err = call_job(fn, payload)
        try:
            conn.send((job_id, ok, value, err))
        except (BrokenPipeError, EOFError, ConnectionResetError):
            return  # the parent is gone (killed): nobody to report to
        except Exception as e:  # an unpicklable result is the job's error
            conn.send((job_id, False, None, f"result not transferable: {e}"))


def describe_exit(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"worker process killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"worker process killed by signal {-code}"
    return f"worker process exited with code {code}"


@dataclass
class _Worker:
    process: Any
    conn: Connection
    job: tuple[str, JobFn, dict[str, Any]] | None = None
    started: float = 0.0

    @property
    def pid(self) -> int:
        return int(self.process.pid)


@dataclass
class LocalPool:
    """`workers` long-lived processes; a dead or hung one is replaced by a fresh one."""

    workers: int
    job_timeout_s: float | None = None
    start_method: str = "spawn"  # a clean interpreter: no inherited threads or PyBullet state
    _pool: list[_Worker] = field(default_factory=list)
    _queue: deque[tuple[str, JobFn, dict[str, Any]]] = field(default_factory=deque)
    _done: deque[JobResult] = field(default_factory=deque)

    def __post_init__(self) -> None:
        if self.workers < 1:
            raise ValueError("workers must be >= 1")
        self._ctx = mp.get_context(self.start_method)

    @property
    def outstanding(self) -> int:
        return len(self._queue) + len(self._done) + sum(w.job is not None for w in self._pool)

    @property
    def pids(self) -> list[int]:
        return [w.pid for w in self._pool]

    def submit(self, job_id: str, fn: JobFn, payload: dict[str, Any]) -> None:
        self._queue.append((job_id, fn, payload))
        self._dispatch()

    def _spawn(self) -> _Worker:
        parent, child = self._ctx.Pipe()
        with environment({k: os.environ.get(k) or v for k, v in WORKER_ENV.items()}):
            proc = self._ctx.Process(target=_worker_main, args=(child,), daemon=True)
            proc.start()
        child.close()
        return _Worker(proc, parent)

    def _dispatch(self) -> None:
        while self._queue:
            idle = next((w for w in self._pool if w.job is None), None)
            if idle is None:
                if len(self._pool) >= self.workers:
                    return
                idle = self._spawn()
                self._pool.append(idle)
            job = self._queue.popleft()
            idle.job, idle.started = job, time.monotonic()
            try:
                idle.conn.send(job)
            except (BrokenPipeError, OSError):
                self._retire(idle)

    def _retire(self, w: _Worker, error: str | None = None) -> None:
        """Record the worker's job as failed and drop the worker (a new one is spawned).

        `error` None: the worker died; the message says how.
        """
        assert w.job is not None
        if error is None:
            w.process.join(5)
            error = describe_exit(w.process.exitcode)
        self._done.append(JobResult(w.job[0], False, None, error))
        w.job = None
        if w.process.is_alive():
            w.process.kill()
        w.process.join(5)
        w.conn.close()
        self._pool.remove(w)

    def wait_one(self) -> JobResult:
        while not self._done:
            busy = [w for w in self._pool if w.job is not None]
            if not busy:
                raise RuntimeError("wait_one() with no job outstanding")
            timeout = self._next_deadline(busy)
            ready = wait([w.conn for w in busy] + [w.process.sentinel for w in busy], timeout)
            for w in busy:
                if w.conn in ready:
                    self._receive(w)
                elif w.process.sentinel in ready:
                    self._retire(w)
            self._check_timeouts()
            self._dispatch()
        return self._done.popleft()

    def _receive(self, w: _Worker) -> None:
        try:
            job_id, ok, value, err = w.conn.recv()
        except (EOFError, OSError):
            self._retire(w)
            return
        self._done.append(JobResult(job_id, ok, value, err))
        w.job = None

    def _next_deadline(self, busy: list[_Worker]) -> float | None:
        if self.job_timeout_s is None:
            return None
        now = time.monotonic()
        return max(0.0, min(w.started + self.job_timeout_s - now for w in busy))

    def _check_timeouts(self) -> None:
        if self.job_timeout_s is None:
            return
        now = time.monotonic()
        for w in [w for w in self._pool if w.job is not None]:
            if now - w.started > self.job_timeout_s:
                self._retire(w, f"timed out after {self.job_timeout_s:g} s (worker killed)")

    def close(self) -> None:
        for w in self._pool:
            try:
                w.conn.send(None)
            except (BrokenPipeError, OSError):
                pass
        for w in self._pool:
            w.process.join(2)
            if w.process.is_alive():
                w.process.kill()
                w.process.join(2)
            w.conn.close()
        self._pool.clear()

    def __enter__(self) -> LocalPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
