"""Records of values the package made itself, built without validating them again.

Validating a record is two costs: building the schema's validator, once a process (pydantic
builds it at the record's first use: 9-27 M instructions for each of the plan's records, the
object's and the hand's file, a tenth of a `vftwin plan` process), and checking each value.
The planner's own steps, snapshots and plan records are made from values that are in range by
construction (the model's states, the built-in primitives' commands, an object and a hand that
were validated when their files were read), so `trusted(Model, data)` builds them as
`Model.model_validate(data)` would, with `model_construct` and no check: nested mappings
become their records (the field's annotation says which; a discriminated union's member by its
literal fields), integers in float fields floats, lists in tuple fields tuples, and the keys
given are the record's set fields, as validation makes them.

Never for what a file, a plugin or a user gives: those are validated (`validate.parse`).
tests/schemas/test_trusted.py checks that every paper plan's records equal their validated
copies.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Mapping
from functools import cache
from typing import Any, Literal, TypeVar, get_args, get_origin

from pydantic import BaseModel

M = TypeVar("M", bound=BaseModel)


def trusted(model: type[M], data: Mapping[str, Any]) -> M:
    """`model`'s record of `data` (by field names or aliases), built without validation."""
    names = _names(model)
    fields = model.model_fields
    values = {}
    for key, v in data.items():
        name = names[key]
        values[name] = _value(fields[name].annotation, v)
    return model.model_construct(_fields_set=set(values), **values)


@cache
def _names(model: type[BaseModel]) -> dict[str, str]:
    """A record's field names by what a mapping may key them with (name or alias)."""
    out = {}
    for name, f in model.model_fields.items():
        out[name] = name
        if f.alias:
            out[f.alias] = name
    return out


def _is_record(t: Any) -> bool:
    return isinstance(t, type) and issubclass(t, BaseModel)


@cache
def _literals(model: type[BaseModel]) -> tuple[tuple[str, tuple[Any, ...]], ...]:
    """The fields of `model` typed as literals, with their values (a union's tags)."""
    out = []
    for name, f in model.model_fields.items():
        if get_origin(f.annotation) is Literal:
            out.append((f.alias or name, get_args(f.annotation)))
    return tuple(out)


def _member(records: list[type[BaseModel]], v: Mapping[str, Any]) -> type[BaseModel]:
    """The member of a union of records whose literal fields `v` matches."""
    if len(records) == 1:
        return records[0]
    for r in records:
        tags = _literals(r)
        if tags and all(v.get(k, vals[0]) in vals for k, vals in tags):
            return r
    raise ValueError(f"no record of {[r.__name__ for r in records]} matches {dict(v)!r}")


def _value(ann: Any, v: Any) -> Any:
    if v is None or isinstance(v, BaseModel):
        return v
    origin = get_origin(ann)
    if origin is typing.Annotated:
        return _value(get_args(ann)[0], v)
    if _is_record(ann):
        return trusted(ann, v) if isinstance(v, Mapping) else v
    if origin in (typing.Union, types.UnionType):
        args = [a for a in get_args(ann) if a is not type(None)]
        records = [a for a in args if _is_record(a)]
        if isinstance(v, Mapping) and records:
            return trusted(_member(records, v), v)
        return _value(args[0], v) if len(args) == 1 else v
    if origin is list and isinstance(v, (list, tuple)):
        (arg,) = get_args(ann) or (Any,)
        return [_value(arg, x) for x in v]
    if origin is dict and isinstance(v, Mapping):
        args = get_args(ann)
        return {k: _value(args[1], x) for k, x in v.items()} if len(args) == 2 else dict(v)
    if origin is tuple and isinstance(v, (list, tuple)):
        args = get_args(ann)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_value(args[0], x) for x in v)
        return tuple(_value(a, x) for a, x in zip(args, v, strict=False)) if args else tuple(v)
    if ann is float and type(v) is int:
        return float(v)
    return v
