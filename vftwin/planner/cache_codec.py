"""The disk cache's encoding: data only, never code.

A value is written as JSON text in which JSON's own lists, numbers (non-finite ones included),
strings, booleans and null stand for themselves and everything else is a one-key JSON object
naming what it is: `{"t": [...]}` a tuple, `{"d": [k, v, ...]}` a dict with any keys,
`{"C": [...]}` a table (tuple keys, values of scalars and tuples) by columns,
`{"a": [dtype, shape, base64]}` a numeric numpy array, `{"w": base64}` a shapely geometry as
WKB, `{"g": [grasp, d_left, d_right, z]}` a grasp state, ... Objects are written as their
state and rebuilt only for the classes in `ALLOWED`, which the code registers (`allow`): a
name read from a file is looked up there and nowhere else, so reading never imports a module,
calls a constructor named by the file, or runs anything but these functions. Objects the
reader supplies (the object, the hand, the problem, its constraints) are written as
references (`{"r": name}`) and resolved against the reader's own. Anything else cannot be
encoded (`EncodeError`): that entry is not cached.

Reading is one JSON decoder with an object hook: the C parser builds the lists and numbers,
the hook only the tagged values (a grasp space's record of a few hundred grasps in about a
millisecond). A long table (a heuristic's memo of thousands of rows) is written by columns,
its numbers as 8-byte binary: zip and numpy (C code) build its rows, never a parse of
decimal text or a Python call per row. Decoding a malformed or hostile text raises
`DecodeError` (any failure inside is turned into it): the cache treats the entry as absent.
"""

from __future__ import annotations

import base64
import json
import math
from collections.abc import Callable
from pathlib import Path, PurePath
from typing import Any

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from vftwin.model.grasp import GraspState

ALLOWED: dict[str, type] = {}
_NUMERIC_KINDS = frozenset("biuf")
MAX_DIM = 1 << 26  # elements in one array (a hostile shape cannot ask for terabytes)
SMALL_ARRAY = 64  # elements: an array this small is written as its numbers
COLUMNS_FROM = 24  # rows: a table this long is written by columns, a shorter one by rows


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


class Encoder:
    """Encodes values; `refs` maps objects (by identity) to the names the reader supplies."""

    def __init__(self, refs: dict[int, str] | None = None) -> None:
        self.refs = refs or {}

    def __call__(self, x: Any) -> Any:  # noqa: C901  (one dispatch on the value's type)
        t = type(x)
        if x is None or t is bool or t is str or t is int or t is float:
            return x
        r = self.refs.get(id(x))
        if r is not None:
            return {"r": r}
        if t is GraspState:
            return {"g": [x.grasp, x.d_left, x.d_right, x.z]}
        if t is tuple:
            return {"t": [self(v) for v in x]}
        if t is list:
            if len(x) > 1 and _plain(x):
                return {"J": json.dumps(x, separators=(",", ":"))}
            return [self(v) for v in x]
        if isinstance(x, dict) and (t is dict or _name(t) not in ALLOWED):
            if x and all(type(k) is tuple and _tuple_tree(k) and _tuple_tree(v)
                         for k, v in x.items()):  # a table of rows
                if len(x) < COLUMNS_FROM:  # a few rows: by rows (less to set up)
                    return {"T": [e for kv in x.items() for e in kv]}
                return _columns_of(x)
            if _plain(x):
                return {"J": json.dumps(x, separators=(",", ":"))}
            out: list[Any] = []
            for k, v in x.items():
                out.append(self(k))
                out.append(self(v))
            return {"d": out}
        if isinstance(x, np.ndarray):
            if x.dtype.kind not in _NUMERIC_KINDS:
                raise EncodeError(f"array of dtype {x.dtype}")
            if x.size <= SMALL_ARRAY and x.dtype.kind in "fi" and x.dtype.itemsize == 8:
                # as numbers (exact: JSON floats round-trip): read 5x faster than base64
                return {"v": [x.dtype.str, list(x.shape), x.ravel().tolist()]}
            a = np.ascontiguousarray(x)
            return {"a": [a.dtype.str, list(a.shape), base64.b64encode(a.tobytes()).decode()]}
        if isinstance(x, np.generic):
            return self(x.item())
        if isinstance(x, float):
            return float(x)
        if isinstance(x, int):
            return int(x)
        if t is set or t is frozenset:
            return {"s" if t is set else "z": [self(v) for v in x]}
        if t is bytes:
            return {"b": base64.b64encode(x).decode()}
        if isinstance(x, PurePath):
            return {"p": str(x)}
        if isinstance(x, BaseGeometry):
            return {"w": base64.b64encode(shapely.to_wkb(x)).decode()}
        name = _name(t)
        if name not in ALLOWED:
            raise EncodeError(f"{name} is not a type the disk cache stores")
        if _is_namedtuple(x):
            return {"n": [name, *map(self, x)]}
        return {"o": [name, self(state_of(x))]}


def _slots_state(x: Any) -> dict:
    d = dict(getattr(x, "__dict__", {}))
    for cls in type(x).__mro__:
        for s in getattr(cls, "__slots__", ()):
            if s != "__dict__" and s != "__weakref__" and hasattr(x, s):
                d[s] = getattr(x, s)
    return d


_SCALARS = (type(None), bool, int, float, str)


def _tuple_tree(x: Any) -> bool:
    """Scalars and tuples of them (nested): what a table row holds, written as JSON lists."""
    t = type(x)
    if t is tuple:
        return all(_tuple_tree(v) for v in x)
    return t in _SCALARS


def _shape(x: Any) -> Any:
    """The nesting of a table row's key or value: 0 for a scalar, a tuple of its parts'."""
    return tuple([_shape(v) for v in x]) if type(x) is tuple else 0


def _leaves(x: Any, out: list) -> list:
    if type(x) is tuple:
        for v in x:
            _leaves(v, out)
    else:
        out.append(x)
    return out


def _has_empty(shape: Any) -> bool:
    return shape == () or (type(shape) is tuple and any(map(_has_empty, shape)))


def _columns_of(x: dict) -> dict:
    """A table of rows (tuple keys, values of scalars and tuples) by columns: the rows of
    each shape of (key, value) as one list per scalar position, read back by zip (C code
    builds the tuples); `order` the shape group of each row when there are several (None: one),
    so the table comes back in its order. A table with an empty tuple is written by rows."""
    groups: dict[tuple, list] = {}
    order = []
    for k, v in x.items():
        sh = (_shape(k), _shape(v))
        g = groups.get(sh)
        if g is None:
            if _has_empty(sh[0]) or _has_empty(sh[1]):
                return {"T": [e for kv in x.items() for e in kv]}
            g = groups[sh] = [len(groups), []]
        order.append(g[0])
        g[1].append(_leaves(v, _leaves(k, [])))
    out = [[_shape_json(sk), _shape_json(sv), [_column(c) for c in zip(*rows, strict=True)]]
           for (sk, sv), (_, rows) in groups.items()]
    return {"C": [order if len(groups) > 1 else None, out]}


_INT64 = (-(1 << 63), (1 << 63) - 1)


def _column(c: tuple) -> Any:
    """A column as JSON: its numbers as 8-byte little-endian binary in base64 ("f" floats,
    "i" integers: read back exactly, by numpy, without parsing decimal text), else a list."""
    if len(c) >= COLUMNS_FROM:
        types = set(map(type, c))
        if types == {float}:
            return "f" + base64.b64encode(np.array(c, dtype="<f8").tobytes()).decode()
        if types == {int} and _INT64[0] <= min(c) and max(c) <= _INT64[1]:
            return "i" + base64.b64encode(np.array(c, dtype="<i8").tobytes()).decode()
    return list(c)


def _shape_json(shape: Any) -> Any:
    return [_shape_json(s) for s in shape] if type(shape) is tuple else 0


def _plain(x: Any) -> bool:
    """JSON's own values only (dicts with string keys, lists, scalars): written as JSON text,
    read back by the C parser alone."""
    t = type(x)
    if t is dict:
        return all(type(k) is str and _plain(v) for k, v in x.items())
    if t is list:
        return all(_plain(v) for v in x)
    return t in _SCALARS


def _tupled(v: Any) -> Any:
    if type(v) is list:
        if list not in map(type, v):  # flat (the usual row): tuple() in C
            return tuple(v)
        return tuple([_tupled(e) if type(e) is list else e for e in v])
    return v


def _rows(v: Any) -> dict:
    items = _list(v)
    if len(items) % 2:
        raise DecodeError("a table with an odd number of items")
    keys, values = items[0::2], items[1::2]
    if keys and set(map(type, keys)) != {list}:
        raise DecodeError("a table row's key is not a tuple")
    vals = values if list not in map(type, values) else map(_tupled, values)
    try:  # flat keys (the usual rows): tuple() in C
        return dict(zip(map(tuple, keys), vals, strict=True))
    except TypeError:  # a key with a tuple in it (a list, unhashable, until converted)
        return dict(zip(map(_tupled, keys), map(_tupled, values), strict=True))


_COLUMN_TYPES = frozenset((type(None), bool, int, float, str))
_BINARY_COLUMNS = {"f": np.dtype("<f8"), "i": np.dtype("<i8")}


def _zipped(shape: Any, cols: Any) -> Any:
    """The rows' keys or values of one shape: a column, or tuples zipped from columns."""
    if shape == 0 and type(shape) is int:
        col = next(cols)
        if type(col) is str and col[:1] in _BINARY_COLUMNS:
            raw = base64.b64decode(col[1:], validate=True)
            return np.frombuffer(raw, dtype=_BINARY_COLUMNS[col[0]]).tolist()
        if type(col) is not list or not set(map(type, col)) <= _COLUMN_TYPES:
            raise DecodeError("a table's column is not a list of scalars")
        return col
    if type(shape) is not list or not shape:
        raise DecodeError("a bad table row shape")
    return zip(*[_zipped(s, cols) for s in shape], strict=True)


def _by_columns(v: Any) -> dict:
    order, groups = _list(v, 2)
    parts = []
    for g in _list(groups):
        sk, sv, cols = _list(g, 3)
        if type(sk) is not list:
            raise DecodeError("a table row's key is not a tuple")
        it = iter(_list(cols))
        keys = _zipped(sk, it)
        values = _zipped(sv, it)
        if next(it, None) is not None:
            raise DecodeError("a table with columns of no row")
        parts.append(list(zip(keys, values, strict=True)))
    if order is None:
        if len(parts) != 1:
            raise DecodeError("a table of several shapes without their order")
        return dict(parts[0])
    if (type(order) is not list or len(order) != sum(map(len, parts))
            or any(order.count(i) != len(p) for i, p in enumerate(parts))):
        raise DecodeError("a table's row order does not match its rows")
    its = [iter(p) for p in parts]
    return dict(map(next, map(its.__getitem__, order)))


def _json(v: Any) -> Any:
    return json.loads(_str(v))  # the C parser alone: lists, dicts, numbers, strings


class Decoder:
    """Decodes what Encoder wrote, one tagged value at a time (the json object hook: inner
    values are decoded before the value holding them); `objs` resolves references by name."""

    def __init__(self, objs: dict[str, Any] | None = None) -> None:
        self.objs = objs or {}
        self.tags = {**_TAGS, "r": self._ref} if objs else _TAGS

    def __call__(self, node: dict) -> Any:
        if len(node) != 1:
            raise DecodeError("an untagged object")
        ((tag, v),) = node.items()
        f = self.tags.get(tag)
        if f is None:
            raise DecodeError(f"unknown tag {tag!r}")
        return f(v)

    def _ref(self, name: Any) -> Any:
        try:
            return self.objs[name]
        except (KeyError, TypeError):
            raise DecodeError(f"a reference to {name!r}, which the reader has not") from None


def _no_ref(name: Any) -> Any:
    raise DecodeError(f"a reference to {name!r}, which the reader has not")


def _list(v: Any, n: int | None = None) -> list:
    if type(v) is not list or (n is not None and len(v) != n):
        raise DecodeError("not a list" if n is None else f"not a list of {n}")
    return v


def _dict(v: Any) -> dict:
    items = _list(v)
    if len(items) % 2:
        raise DecodeError("a dict with an odd number of items")
    it = iter(items)
    return dict(zip(it, it, strict=True))


def _state(v: Any) -> GraspState:
    g, dl, dr, z = _list(v, 4)
    if type(g) is not int:
        raise DecodeError("a grasp state's grasp is not an int")
    return GraspState(g, _num(dl), _num(dr), _num(z))


def _array(v: Any) -> np.ndarray:
    dt, shape, data = _list(v, 3)
    dtype = np.dtype(_str(dt))
    if dtype.kind not in _NUMERIC_KINDS or type(shape) is not list:
        raise DecodeError("not a numeric array")
    dims = [int(s) for s in shape]
    if any(s < 0 for s in dims) or math.prod(dims) > MAX_DIM:
        raise DecodeError("a bad array shape")
    raw = base64.b64decode(_str(data), validate=True)
    return np.frombuffer(bytearray(raw), dtype=dtype).reshape(dims)


_SMALL_DTYPES = {np.dtype(t).str: np.dtype(t) for t in ("<f8", "<i8")}


def _small_array(v: Any) -> np.ndarray:
    # anything else than what the encoder writes fails inside numpy (-> DecodeError)
    dt, shape, values = v
    if type(values) is not list or type(shape) is not list:
        raise DecodeError("not a numeric array")
    a = np.array(values, dtype=_SMALL_DTYPES[dt])
    return a if len(shape) == 1 and shape[0] == len(values) else a.reshape(shape)


def _namedtuple(v: Any) -> Any:
    name, *values = _list(v)
    cls = ALLOWED.get(name) if type(name) is str else None
    if cls is None or not issubclass(cls, tuple):
        raise DecodeError(f"{name!r} is not a named tuple the disk cache stores")
    return cls(*values)


_TAGS: dict[str, Callable[[Any], Any]] = {
    "t": lambda v: tuple(_list(v)),
    "d": _dict,
    "T": _rows,
    "C": _by_columns,
    "J": _json,
    "g": _state,
    "a": _array,
    "v": _small_array,
    "s": lambda v: set(_list(v)),
    "z": lambda v: frozenset(_list(v)),
    "b": lambda v: base64.b64decode(_str(v), validate=True),
    "p": lambda v: Path(_str(v)),
    "w": lambda v: shapely.from_wkb(base64.b64decode(_str(v), validate=True)),
    "r": _no_ref,
    "n": _namedtuple,
    "o": lambda v: rebuild(*_list(v, 2)),
}
_PLAIN = Decoder()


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
    cls = ALLOWED.get(name) if type(name) is str else None
    if cls is None:
        raise DecodeError(f"type {name!r} is not one the disk cache stores")
    if not isinstance(state, dict) or not set(map(type, state)) <= {str}:
        raise DecodeError(f"the state of {name} is not a dict of names")
    obj = object.__new__(cls)
    setter = getattr(cls, "__setstate__", None)
    if setter is not None and setter is not object.__dict__.get("__setstate__"):
        obj.__setstate__(state)
    elif hasattr(obj, "__dict__"):
        obj.__dict__.update(state)
    else:
        for k, v in state.items():
            object.__setattr__(obj, k, v)
    return obj


def name_of(x: Any) -> str:
    """The name an allowed object's class is stored under (EncodeError: not allowed)."""
    name = _name(type(x))
    if name not in ALLOWED:
        raise EncodeError(f"{name} is not a type the disk cache stores")
    return name


def _num(x: Any) -> float:
    if type(x) is float or type(x) is int:
        return float(x)
    raise DecodeError("not a number")


def _str(x: Any) -> str:
    if type(x) is not str:
        raise DecodeError("not a string")
    return x


def dumps(x: Any, refs: dict[int, str] | None = None) -> bytes:
    """The encoded text of `x` (EncodeError: something in it is not stored)."""
    try:
        return json.dumps(Encoder(refs)(x), separators=(",", ":")).encode()
    except (ValueError, RecursionError) as e:
        raise EncodeError(str(e)) from e


_PLAIN_TEXT = json.JSONDecoder(object_hook=_PLAIN)  # made once (json.loads makes one a call)


def loads(data: bytes, objs: dict[str, Any] | None = None) -> Any:
    """The value `data` encodes; DecodeError for anything that is not what dumps wrote."""
    try:
        text = data.decode() if type(data) is bytes else data  # what dumps writes is ASCII
        dec = json.JSONDecoder(object_hook=Decoder(objs)) if objs else _PLAIN_TEXT
        return dec.decode(text)  # type: ignore[union-attr]
    except DecodeError:
        raise
    except Exception as e:  # malformed text, wrong shapes, bad base64, deep nesting ...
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
