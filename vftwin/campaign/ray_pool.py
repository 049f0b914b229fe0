"""The same jobs on a Ray cluster (`--executor ray`); ray is imported only here."""

from __future__ import annotations

import os
import re
import socket
from pathlib import Path
from typing import Any

from vftwin.campaign.pool import WORKER_ENV, JobFn, JobResult, call_job
from vftwin.errors import InputError

PACKAGE_ROOT = str(Path(__file__).resolve().parents[2])
ANSI = re.compile(r"\x1b\[[0-9;]*m")
RAY_HINT = "--executor ray needs Ray: pip install 'vftwin[ray]' (or 'ray[default]')"


def import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise InputError(RAY_HINT) from None
    return ray


def ray_error_message(e: Exception) -> str:
    """One line: the error's type and the last line of Ray's text, colours removed."""
    lines = [ln.strip() for ln in ANSI.sub("", str(e)).splitlines() if ln.strip()]
    return f"{type(e).__name__}: {lines[-1] if lines else ''}"[:500]


def check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """Fail fast on an unreachable `host:port` (ray.init would retry for minutes)."""
    hostport = address.removeprefix("ray://")
    host, _, port = hostport.rpartition(":")
    if address == "auto" or not host or not port.isdigit():
        return  # "auto" or a form Ray resolves itself
    try:
        socket.create_connection((host, int(port)), timeout=timeout_s).close()
    except OSError as e:
        raise InputError(f"cannot reach the Ray cluster at {address!r}: {e}") from None


class RayPool:
    """Each job is a Ray task with one CPU and no retry (a crash is recorded, not re-run).

    Without `address` a local Ray instance with `workers` CPUs is started and shut down at
    `close()`; with one, the jobs go to that cluster, which must have vftwin installed.
    """

    def __init__(self, workers: int, address: str | None = None) -> None:
        ray = import_ray()
        self._ray = ray
        self._own = not ray.is_initialized()
        if self._own:
            if address is not None:
                check_reachable(address)
            kwargs: dict[str, Any] = {"address": address, "log_to_driver": False}
            if address is None:
                # Local workers import vftwin from here even when it is not pip-installed.
                path = os.pathsep.join(p for p in (PACKAGE_ROOT, os.environ.get("PYTHONPATH")) if p)
                kwargs |= {
                    "num_cpus": workers,
                    "include_dashboard": False,
                    "runtime_env": {"env_vars": {"PYTHONPATH": path, **WORKER_ENV}},
                }
            try:
                ray.init(**kwargs)
            except ConnectionError as e:
                raise InputError(f"cannot reach the Ray cluster at {address!r}: {e}") from None
        self._remote = ray.remote(num_cpus=1, max_retries=0)(call_job)
        self._refs: dict[Any, str] = {}

    @property
    def outstanding(self) -> int:
        return len(self._refs)

    def submit(self, job_id: str, fn: JobFn, payload: dict[str, Any]) -> None:
        self._refs[self._remote.remote(fn, payload)] = job_id

    def wait_one(self) -> JobResult:
        if not self._refs:
            raise RuntimeError("wait_one() with no job outstanding")
        ready, _ = self._ray.wait(list(self._refs), num_returns=1)
        ref = ready[0]
        job_id = self._refs.pop(ref)
        try:
            ok, value, err = self._ray.get(ref)
        except self._ray.exceptions.RayError as e:  # worker crashed, node died, ...
            return JobResult(job_id, False, None, ray_error_message(e))
        return JobResult(job_id, ok, value, err)

    def close(self) -> None:
        for ref in list(self._refs):
            self._ray.cancel(ref, force=True)
        self._refs.clear()
        if self._own:
            self._ray.shutdown()
