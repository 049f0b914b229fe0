"""Environment variables set for a while and put back as they were."""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager


def _put(values: Mapping[str, str | None]) -> None:
    for k, v in values.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


@contextmanager
def environment(changes: Mapping[str, str | None]) -> Iterator[None]:
    """Within the block each variable of `changes` is set to its value (None: unset); after
    it, every one of them is as it was before (also those the block changed itself)."""
    saved = {k: os.environ.get(k) for k in changes}
    try:
        _put(changes)
        yield
    finally:
        _put(saved)
