"""The disk cache's encoding: data only, never code.

A value is written as MessagePack (https://msgpack.org, the `msgpack` library's C packer and
unpacker), in which MessagePack's own nil, booleans, integers (64-bit), floats (8-byte IEEE,
non-finite ones included), strings, bytes and maps stand for themselves, arrays stand for
tuples, and everything else is an extension value whose type code names what it is: a list,
a numeric numpy array (dtype, shape and its raw bytes), a shapely geometry (WKB), a grasp
state (one int and three doubles), a set, a path, a JSON document (an object file's: its
lists as MessagePack arrays, read with no hook), an integer beyond 64 bits, an allowed
object or named tuple. Objects are written as their state and rebuilt only for the classes
in `ALLOWED`, which the code registers (`allow`): a name read from a file is looked up there
and nowhere else, so reading never imports a module, calls a constructor named by the file,
or runs anything but these functions. Objects the reader supplies (the object, the hand, the
problem, its constraints) are written as references and resolved against the reader's own.
Anything else cannot be encoded (`EncodeError`): that entry is not cached.

Reading is the C unpacker with one hook for the extension values: a table of thousands of
rows (tuple keys, tuples of numbers) comes back as a dict built in C, its numbers read as
binary, with no Python call per row; a grasp space's record calls the hook only for its
arrays, geometries and objects. Decoding a malformed or hostile text raises `DecodeError`
(any failure inside is turned into it): the cache treats the entry as absent.
"""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Callable
from pathlib import Path, PurePath
from typing import Any

import msgpack
import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from vftwin.model.grasp import GraspState

ALLOWED: dict[str, type] = {}
_NUMERIC_KINDS = frozenset("biuf")
MAX_DIM = 1 << 26  # elements in one array (a hostile shape cannot ask for terabytes)
MAX_NESTING = 64  # extension values inside each other (what the cache writes: under 10)
_INT_RANGE = (-(1 << 63), (1 << 64) - 1)  # what MessagePack holds as an integer

# extension type codes (one byte; part of the cache format, disk_cache.FORMAT)
LIST, ARRAY, GEOMETRY, STATE, SET, FROZENSET, PATH, JSON, BIGINT, OBJECT, NAMEDTUPLE, REF, DOC = (
    range(1, 14))
_STATE = struct.Struct("<qddd")  # a grasp state: grasp, d_left, d_right, z


class EncodeError(TypeError):
    """A value the cache does not store (a function, an unknown class)."""


class DecodeError(ValueError):
    """A cache entry that is not what this code writes."""


def allow(cls: type) -> type:
    """Let instances of `cls` be stored: written as their state (`__getstate__` or their
    `__dict__`), rebuilt with `object.__new__` and `__setstate__` (or the `__dict__`) —
    never `__init__`. Usable as a class decorator."""
    ALLOWED[_name(cls)] = cls
    return cls


def _name(cls: type) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


def _is_namedtuple(x: Any) -> bool:
    return isinstance(x, tuple) and hasattr(type(x), "_fields")


def _pack(x: Any) -> bytes:
    return msgpack.packb(x, use_bin_type=True)


def _ext(code: int, x: Any) -> msgpack.ExtType:
    return msgpack.ExtType(code, _pack(x))


class Encoder:
    """Turns a value into what MessagePack packs natively (exact dicts, tuples, scalars) and
    extension values; `refs` maps objects (by identity) to the names the reader supplies."""

    def __init__(self, refs: dict[int, str] | None = None) -> None:
        self.refs = refs or {}

    def __call__(self, x: Any) -> Any:  # noqa: C901  (one dispatch on the value's type)
        t = type(x)
        if x is None or t is bool or t is str or t is float or t is bytes:
            return x
        if t is int:
            return x if _INT_RANGE[0] <= x <= _INT_RANGE[1] else (
                msgpack.ExtType(BIGINT, str(x).encode()))
        r = self.refs.get(id(x))
        if r is not None:
            return msgpack.ExtType(REF, r.encode())
        if t is GraspState:
            return msgpack.ExtType(STATE, _STATE.pack(x.grasp, float(x.d_left),
                                                      float(x.d_right), float(x.z)))
        if t is tuple:
            return tuple([self(v) for v in x])
        if (t is list or t is dict) and _nested_plain(x):
            return _document(x)
        if t is list:
            return _ext(LIST, tuple([self(v) for v in x]))
        if isinstance(x, dict) and (t is dict or _name(t) not in ALLOWED):
            return {self(k): self(v) for k, v in x.items()}
        if isinstance(x, np.ndarray):
            return msgpack.ExtType(ARRAY, _array_bytes(x))
        if isinstance(x, np.generic):
            return self(x.item())
        if isinstance(x, float):
            return float(x)
        if isinstance(x, int):
            return self(int(x))
        if t is set or t is frozenset:
            return _ext(SET if t is set else FROZENSET, tuple([self(v) for v in x]))
        if isinstance(x, PurePath):
            return msgpack.ExtType(PATH, str(x).encode())
        if isinstance(x, BaseGeometry):
            return msgpack.ExtType(GEOMETRY, shapely.to_wkb(x))
        name = _name(t)
        if name not in ALLOWED:
            raise EncodeError(f"{name} is not a type the disk cache stores")
        if _is_namedtuple(x):
            return _ext(NAMEDTUPLE, (name, *map(self, x)))
        return _ext(OBJECT, (name, self(state_of(x))))


def _document(x: dict | list) -> msgpack.ExtType:
    """A JSON document (an object file's, a plan's): MessagePack whose arrays are its lists,
    unpacked in one call with no hook; JSON text if it holds integers beyond 64 bits."""
    try:
        return msgpack.ExtType(DOC, _pack(x))
    except OverflowError:
        return msgpack.ExtType(JSON, json.dumps(x, separators=(",", ":")).encode())


def _array_bytes(x: np.ndarray) -> bytes:
    """A numeric array as: its dtype's length and text, its number of dimensions, its shape
    (8-byte integers), its raw bytes."""
    if x.dtype.kind not in _NUMERIC_KINDS:
        raise EncodeError(f"array of dtype {x.dtype}")
    a = np.ascontiguousarray(x)
    dt = a.dtype.str.encode()
    return bytes((len(dt), *dt, a.ndim)) + struct.pack(f"<{a.ndim}q", *a.shape) + a.tobytes()


_SCALARS = (type(None), bool, int, float, str)


def _plain(x: Any) -> bool:
    """JSON's own values only (dicts with string keys, lists, scalars)."""
    t = type(x)
    if t is dict:
        return all(type(k) is str and _plain(v) for k, v in x.items())
    if t is list:
        return all(_plain(v) for v in x)
    return t in _SCALARS


def _nested_plain(x: dict | list) -> bool:
    """A JSON document with lists or dicts in it (written as JSON text: one call reads it
    whole); flat lists and dicts of scalars are MessagePack's own."""
    values = x.values() if type(x) is dict else x
    return any(type(v) is list or type(v) is dict for v in values) and _plain(x)


def _slots_state(x: Any) -> dict:
    d = dict(getattr(x, "__dict__", {}))
    for cls in type(x).__mro__:
        for s in getattr(cls, "__slots__", ()):
            if s != "__dict__" and s != "__weakref__" and hasattr(x, s):
                d[s] = getattr(x, s)
    return d


def state_of(x: Any) -> dict:
    """What an allowed object is stored as: its `__getstate__` (or its attributes)."""
    get = getattr(x, "__getstate__", None)
    state = get() if get is not None else None
    if state is None or (type(state) is tuple and state and state[0] is None):
        state = _slots_state(x)
    if not isinstance(state, dict):
        raise EncodeError(f"{_name(type(x))}'s state is not a dict")
    return state


def rebuild(name: Any, state: Any) -> Any:
    """An instance of the allowed class `name` with `state` (never its `__init__`)."""
    how = _REBUILDERS.get(name) if type(name) is str else None
    if how is None:
        how = _rebuilder(name)
    if type(state) is not dict:
        raise DecodeError(f"the state of {name} is not a dict of names")
    for k in state:
        if type(k) is not str:
            raise DecodeError(f"the state of {name} is not a dict of names")
    cls, mode = how
    obj = object.__new__(cls)
    if mode == 0:
        obj.__setstate__(state)
    elif mode == 1:
        obj.__dict__.update(state)
    else:
        for k, v in state.items():
            object.__setattr__(obj, k, v)
    return obj


def _rebuilder(name: Any) -> tuple[type, int]:
    """How instances of the allowed class `name` are rebuilt (0: its `__setstate__`, 1: its
    `__dict__`, 2: its slots), decided once per class."""
    cls = ALLOWED.get(name) if type(name) is str else None
    if cls is None:
        raise DecodeError(f"type {name!r} is not one the disk cache stores")
    setter = getattr(cls, "__setstate__", None)
    if setter is not None and setter is not object.__dict__.get("__setstate__"):
        mode = 0
    else:
        mode = 1 if hasattr(object.__new__(cls), "__dict__") else 2
    _REBUILDERS[name] = (cls, mode)
    return cls, mode


_REBUILDERS: dict[str, tuple[type, int]] = {}


def name_of(x: Any) -> str:
    """The name an allowed object's class is stored under (EncodeError: not allowed)."""
    name = _name(type(x))
    if name not in ALLOWED:
        raise EncodeError(f"{name} is not a type the disk cache stores")
    return name




class Decoder:
    """Decodes what Encoder wrote: MessagePack's C unpacker (arrays as tuples, maps with any
    keys) calling this object for each extension value; `objs` resolves references."""

    def __init__(self, objs: dict[str, Any] | None = None) -> None:
        self.objs = objs or {}
        self.depth = 0  # extension values being decoded inside each other

    def unpack(self, data: bytes) -> Any:
        if self.depth >= MAX_NESTING:  # before the C stack is at risk
            raise DecodeError(f"values nested more than {MAX_NESTING} deep")
        self.depth += 1
        try:
            return msgpack.unpackb(data, use_list=False, strict_map_key=False, raw=False,
                                   ext_hook=self.hook)
        finally:
            self.depth -= 1

    def hook(self, code: int, data: bytes) -> Any:
        """MessagePack's ext_hook: the value of one extension value."""
        f = _EXTENSIONS.get(code)
        if f is None:
            raise DecodeError(f"unknown extension type {code}")
        return f(self, data)

    def _ref(self, data: bytes) -> Any:
        name = data.decode()
        try:
            return self.objs[name]
        except KeyError:
            raise DecodeError(f"a reference to {name!r}, which the reader has not") from None


def _tuple(v: Any, what: str) -> tuple:
    if type(v) is not tuple:
        raise DecodeError(f"{what} that is not an array")
    return v


def _array(_: Decoder, data: bytes) -> np.ndarray:
    end = 2 + data[0] + 8 * data[1 + data[0]]  # past the dtype and the shape (_array_bytes)
    head = data[:end]
    h = _HEADERS.get(head)
    if h is None:
        h = _header(head)
        if len(_HEADERS) < 1024:  # the few kinds of array a cache holds, parsed once each
            _HEADERS[head] = h
    dtype, shape, nbytes = h
    if len(data) - end != nbytes:
        raise DecodeError("an array whose bytes do not fill its shape")
    return np.frombuffer(bytearray(data[end:]), dtype=dtype).reshape(shape)  # writable


def _header(head: bytes) -> tuple[np.dtype, tuple[int, ...], int]:
    n = head[0]
    dtype = np.dtype(head[1:1 + n].decode("ascii"))
    if dtype.kind not in _NUMERIC_KINDS or dtype.hasobject:
        raise DecodeError("not a numeric array")
    nd = head[1 + n]
    shape = struct.unpack_from(f"<{nd}q", head, 2 + n)
    size = math.prod(shape)
    if min(shape, default=0) < 0 or size > MAX_DIM:
        raise DecodeError("a bad array shape")
    return dtype, shape, size * dtype.itemsize


_HEADERS: dict[bytes, tuple[np.dtype, tuple[int, ...], int]] = {}


def _state(_: Decoder, data: bytes) -> GraspState:
    return GraspState(*_STATE.unpack(data))


def _object(d: Decoder, data: bytes) -> Any:
    name, state = _tuple(d.unpack(data), "an object")
    return rebuild(name, state)


def _namedtuple(d: Decoder, data: bytes) -> Any:
    name, *values = _tuple(d.unpack(data), "a named tuple")
    cls = ALLOWED.get(name) if type(name) is str else None
    if cls is None or not issubclass(cls, tuple):
        raise DecodeError(f"{name!r} is not a named tuple the disk cache stores")
    return cls(*values)


def _no_extension(code: int, data: bytes) -> Any:
    raise DecodeError("an extension value inside a document")


_EXTENSIONS: dict[int, Callable[[Decoder, bytes], Any]] = {
    LIST: lambda d, b: list(_tuple(d.unpack(b), "a list")),
    ARRAY: _array,
    GEOMETRY: lambda d, b: shapely.from_wkb(b),
    STATE: _state,
    SET: lambda d, b: set(_tuple(d.unpack(b), "a set")),
    FROZENSET: lambda d, b: frozenset(_tuple(d.unpack(b), "a set")),
    PATH: lambda d, b: Path(b.decode()),
    JSON: lambda d, b: json.loads(b),  # the C parser alone: lists, dicts, numbers, strings
    DOC: lambda d, b: msgpack.unpackb(b, raw=False, ext_hook=_no_extension),  # lists as lists
    BIGINT: lambda d, b: int(b.decode("ascii")),
    OBJECT: _object,
    NAMEDTUPLE: _namedtuple,
    REF: Decoder._ref,
}


def dumps(x: Any, refs: dict[int, str] | None = None) -> bytes:
    """The encoded bytes of `x` (EncodeError: something in it is not stored)."""
    try:
        return _pack(Encoder(refs)(x))
    except EncodeError:
        raise
    except (ValueError, TypeError, OverflowError, RecursionError) as e:
        raise EncodeError(str(e)) from e


def loads(data: bytes, objs: dict[str, Any] | None = None) -> Any:
    """The value `data` encodes; DecodeError for anything that is not what dumps wrote."""
    try:
        return Decoder(objs).unpack(data)
    except DecodeError:
        raise
    except Exception as e:  # malformed bytes, wrong shapes, unhashable keys, deep nesting ...
        raise DecodeError(f"{type(e).__name__}: {e}") from None


def _allow_model() -> None:
    """The model's classes the cache stores (the planner's own register where they live)."""
    from vftwin.model.geometry import Face
    from vftwin.model.grasp import Grasp, PivotFrame, Rotation
    from vftwin.model.hand import Hand
    from vftwin.model.objects import ObjectModel, Region, StartGrasp, Task

    for cls in (Face, Grasp, PivotFrame, Rotation, Hand, ObjectModel, Region, StartGrasp, Task):
        allow(cls)


_allow_model()
