"""The same jobs on a Ray cluster (`--executor ray`); ray is imported only here."""

from __future__ import annotations

from typing import Any

from vftwin.campaign.executor import JobFn, JobResult, call_job
from vftwin.errors import InputError

RAY_HINT = "--executor ray needs Ray: pip install 'vftwin[ray]' (or 'ray[default]')"


def import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise InputError(RAY_HINT) from None
    return ray


class RayExecutor:
    """Each job is a Ray task with one CPU and no retry (a crash is recorded, not re-run).

    Without `address` a local Ray instance with `workers` CPUs is started and shut down at
    `close()`; with one, the jobs go to that cluster, which must have vftwin installed.
    """

    def __init__(self, workers: int, address: str | None = None) -> None:
        ray = import_ray()
        self._ray = ray
        self._own = not ray.is_initialized()
        if self._own:
            kwargs: dict[str, Any] = {"address": address, "log_to_driver": False}
            if address is None:
                kwargs |= {"num_cpus": workers, "include_dashboard": False}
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
            first = str(e).strip().splitlines()[0] if str(e).strip() else ""
            return JobResult(job_id, False, None, f"{type(e).__name__}: {first}"[:500])
        return JobResult(job_id, ok, value, err)

    def close(self) -> None:
        for ref in list(self._refs):
            self._ray.cancel(ref, force=True)
        self._refs.clear()
        if self._own:
            self._ray.shutdown()
