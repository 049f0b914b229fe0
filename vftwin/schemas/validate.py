"""Validation of data read from disk against a schema, with errors as one line for the user.

`parse(Model, data, where)` returns the typed record or raises `InputError` naming the file,
the field path and what was expected, e.g.
``square_prism/object.json: tasks.1.start.d_left: expected a finite number of m, got 'abc'``.
"""


from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from vftwin.errors import InputError
from vftwin.schemas.base import shown

M = TypeVar("M", bound=BaseModel)

_KIND = {
    "dict_type": "an object (mapping)",
    "model_type": "an object (mapping)",
    "model_attributes_type": "an object (mapping)",
    "list_type": "a list",
    "tuple_type": "a list",
    "string_type": "a string",
    "bool_type": "true or false",
    "int_type": "an integer",
    "float_type": "a finite number",
}


def field_path(loc: tuple[Any, ...]) -> str:
    return ".".join(str(p) for p in loc) or "(top level)"


def data_loc(loc: tuple[Any, ...], data: Any) -> tuple[Any, ...]:
    """The error's location as keys and indices of the data: without the union tags pydantic
    puts in (`shape.box.size` is `shape.size` in the file)."""
    out: list[Any] = []
    node = data
    for i, p in enumerate(loc):
        if isinstance(node, dict) and p in node:
            node = node[p]
        elif isinstance(node, list) and isinstance(p, int) and 0 <= p < len(node):
            node = node[p]
        elif i < len(loc) - 1 or (isinstance(p, str) and p.startswith("function-")):
            continue  # a tag of a union member, not a key
        out.append(p)
    return tuple(out)


def describe_error(err: dict[str, Any], data: Any = None) -> str:
    """One pydantic error as 'path: what was expected, got what'."""
    loc = data_loc(tuple(err["loc"]), data)
    t, got = err["type"], err.get("input")
    if t == "extra_forbidden":
        return f"{field_path(loc)}: unknown key {loc[-1]!r}" if loc else "unknown key"
    if t == "missing":
        return f"{field_path(loc)}: missing (required key {loc[-1]!r})"
    if t == "vftwin":
        return f"{field_path(loc)}: {err['msg']}"
    if t in _KIND:
        return f"{field_path(loc)}: expected {_KIND[t]}, got {shown(got)}"
    if t == "literal_error":
        exp = err.get("ctx", {}).get("expected", "")
        return f"{field_path(loc)}: expected {exp}, got {shown(got)}"
    if t == "union_tag_invalid":
        ctx = err.get("ctx", {})
        key = str(ctx.get("discriminator", "kind")).strip("'")
        return (f"{field_path(loc + (key,))}: expected one of {ctx.get('expected_tags', '')}, "
                f"got {shown(ctx.get('tag'))}")
    if t == "union_tag_not_found":
        key = str(err["ctx"]["discriminator"]).strip("'")
        return f"{field_path(loc + (key,))}: missing (required key {key!r})"
    ctx = err.get("ctx", {})
    if t in ("too_short", "too_long"):
        n = ctx.get("min_length" if t == "too_short" else "max_length")
        most = "at least" if t == "too_short" else "at most"
        return (f"{field_path(loc)}: expected {most} {n} {'entry' if n == 1 else 'entries'}, "
                f"got {ctx.get('actual_length')}")
    if t == "string_too_long":
        return (f"{field_path(loc)}: expected at most {ctx.get('max_length')} characters, "
                f"got {len(got) if isinstance(got, str) else shown(got)}")
    if t == "string_pattern_mismatch":
        return (f"{field_path(loc)}: expected a string matching {ctx.get('pattern')}, "
                f"got {shown(got)}")
    msg = str(err.get("msg", t))
    msg = msg[0].lower() + msg[1:] if msg else t
    if msg.startswith("value error, "):
        msg = msg[len("value error, "):]
    return f"{field_path(loc)}: {msg}, got {shown(got)}"


def misspelt_key(errs: list[Any], data: Any = None) -> str | None:
    """An unknown key next to a missing required one it resembles: a misspelt key."""
    import difflib

    if sum(err["type"] == "extra_forbidden" for err in errs) > 2:
        return None  # many unknown keys: another kind of file, not a typo
    missing: dict[tuple, list[str]] = {}
    for err in errs:
        loc = data_loc(tuple(err["loc"]), data) if err["type"] == "missing" else ()
        if loc:
            missing.setdefault(loc[:-1], []).append(str(loc[-1]))
    for err in errs:
        loc = data_loc(tuple(err["loc"]), data) if err["type"] == "extra_forbidden" else ()
        if not loc:
            continue
        near = difflib.get_close_matches(str(loc[-1]), missing.get(loc[:-1], []), n=1,
                                         cutoff=0.8)
        if near:
            return (f"{field_path(loc)}: unknown key {loc[-1]!r}: did you mean {near[0]!r} "
                    "(a required key, missing)?")
    return None


def first_error(e: ValidationError, data: Any = None) -> str:
    errs = e.errors(include_url=False)
    more = f" (and {len(errs) - 1} more)" if len(errs) > 1 else ""
    typo = misspelt_key(errs, data)
    if typo:
        more = f" (and {len(errs) - 2} more)" if len(errs) > 2 else ""
        return typo + more
    return describe_error(errs[0], data) + more


def parse(model: type[M], data: Any, where: str | None) -> M:
    """Validate `data` as a `model` record; InputError in one line otherwise."""
    try:
        return model.model_validate(data)
    except ValidationError as e:
        raise InputError(first_error(e, data), where) from None
    except RecursionError:
        raise InputError("nested too deeply", where) from None
