"""Atomic file writes: a temporary file in the same folder, then a rename."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

MAX_FILE_BYTES = 16 * 1024 * 1024  # the largest JSON file vftwin reads (VFTWIN_MAX_FILE_MB)
MAX_FILE_ENV = "VFTWIN_MAX_FILE_MB"


def max_file_bytes() -> int:
    try:
        return int(float(os.environ[MAX_FILE_ENV]) * 1024 * 1024)
    except (KeyError, ValueError):
        return MAX_FILE_BYTES


def read_bytes_limited(path: Path | str, what: str = "file", limit: int | None = None) -> bytes:
    """The bytes of a file no larger than `limit` (default: max_file_bytes()), or InputError."""
    from vftwin.errors import InputError

    path = Path(path)
    limit = max_file_bytes() if limit is None else limit
    try:
        with path.open("rb") as fh:
            size = os.fstat(fh.fileno()).st_size  # a regular file: refused before reading
            data = fh.read(limit + 1) if size <= limit else b""
    except OSError as e:
        raise InputError(f"cannot read {what}: {e.strerror}", str(path)) from None
    if size > limit or len(data) > limit:
        raise InputError(
            f"{what} is larger than the limit of {limit / 2**20:g} MB that vftwin reads "
            f"(set {MAX_FILE_ENV} to raise it)",
            str(path),
        )
    return data


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise ValueError(f"duplicate key {k!r}")
        out[k] = v
    return out


class NonFinite:
    """What a NaN/Infinity literal parses to: not a number, so every schema refuses it with
    the field's name (JSON has no such numbers; Python's json module accepts them)."""

    def __init__(self, literal: str) -> None:
        self.json_literal = literal

    def __repr__(self) -> str:
        return self.json_literal


def parse_json_text(text: str | bytes) -> Any:
    """JSON with duplicate keys refused (ValueError) and NaN/Infinity kept as NonFinite."""
    if isinstance(text, bytes):
        text = text.decode("utf-8")
    return json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=NonFinite)


def read_json(path: Path | str, what: str = "file") -> Any:
    """Parse a JSON file; unreadable, oversized or malformed files raise InputError naming it."""
    path = Path(path)
    return read_json_text(read_bytes_limited(path, what), what, str(path))


def read_stream_limited(stream: Any, what: str = "input", where: str | None = None,
                        limit: int | None = None) -> bytes:
    """At most `limit` bytes (default: max_file_bytes()) of a stream such as sys.stdin, read
    to its end; more is refused (InputError naming `where`) like a file over the limit."""
    from vftwin.errors import InputError

    limit = max_file_bytes() if limit is None else limit
    if stream is None:  # Python's sys.stdin when file descriptor 0 is closed
        raise InputError(f"cannot read {what}: no input stream (stdin is closed)", where)
    raw = getattr(stream, "buffer", stream)  # a text stream's bytes underneath, when it has any
    try:
        data = raw.read(limit + 1)
    except UnicodeDecodeError as e:  # a text stream without bytes underneath
        raise InputError(f"cannot read {what}: not UTF-8 text ({e.reason})", where) from None
    except (OSError, ValueError) as e:  # closed, or not readable (pytest's captured stdin)
        raise InputError(f"cannot read {what}: {e}", where) from None
    if isinstance(data, str):
        data = data.encode("utf-8", "surrogateescape")
    if len(data) > limit:
        raise InputError(
            f"{what} is larger than the limit of {limit / 2**20:g} MB that vftwin reads "
            f"(set {MAX_FILE_ENV} to raise it)", where)
    return bytes(data)


def read_json_text(data: bytes | str, what: str = "file", where: str | None = None) -> Any:
    """Parse JSON text by the rules of read_json (the one reader of files and of stdin): the
    size limit, UTF-8, duplicate keys and NaN literals (parse_json_text), nesting too deep
    for the parser; each an InputError naming `where`."""
    from vftwin.errors import InputError

    raw = data.encode("utf-8", "surrogateescape") if isinstance(data, str) else data
    limit = max_file_bytes()
    if len(raw) > limit:
        raise InputError(
            f"{what} is larger than the limit of {limit / 2**20:g} MB that vftwin reads "
            f"(set {MAX_FILE_ENV} to raise it)", where)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(
            f"not UTF-8 text (byte 0x{raw[e.start]:02x} at offset {e.start})", where
        ) from None
    try:
        return parse_json_text(text)
    except json.JSONDecodeError as e:
        raise InputError(
            f"not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})", where
        ) from None
    except RecursionError:
        raise InputError("not valid JSON: nested too deeply", where) from None
    except ValueError as e:  # duplicate keys, a number of too many digits
        raise InputError(f"not valid JSON: {e}", where) from None


def flock_waiting(fd: int, timeout_s: float, busy: str, where: str,
                  poll_s: float = 0.01) -> None:
    """Take an exclusive flock on `fd`, waiting up to `timeout_s` for whoever holds it;
    then InputError(`busy`, `where`). Released when `fd` is closed."""
    import fcntl
    import time

    from vftwin.errors import InputError

    deadline = time.monotonic() + timeout_s
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return
        except BlockingIOError:
            if time.monotonic() > deadline:
                raise InputError(busy, where) from None
            time.sleep(poll_s)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: Path | str, data: bytes) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; a normal file is what we mean
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path | str, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def atomic_write_json(path: Path | str, obj: Any) -> None:
    atomic_write_text(path, json.dumps(obj, indent=1) + "\n")


@contextmanager
def atomic_dir(final: Path | str, replace: bool = False) -> Iterator[Path]:
    """Build a folder under a temporary name beside `final`; rename it into place on success.

    With `replace`, an existing `final` is swapped out only after the new one is complete.
    """
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.", suffix=".tmp", dir=final.parent))
    os.chmod(tmp, 0o777 & ~_umask())
    try:
        yield tmp
        if final.exists():
            if not replace:
                raise FileExistsError(str(final))
            old = final.with_name(f".{final.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(final, old)
            os.replace(tmp, final)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
