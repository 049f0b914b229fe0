"""Seeded mutations of a valid document, generated from its JSON Schema (docs/schemas/).

Walking the document beside its schema gives every field's kind (number, integer, string,
name, enumeration, boolean, object, list, open mapping) and whether it is required; each
mutation says whether the result must be refused (`invalid`) or accepted (`valid`), or
whether only the file's meaning decides (`either`: deleting an optional key another field
may depend on).
"""

from __future__ import annotations

import copy
import json
import random
from dataclasses import dataclass
from typing import Any

Path_ = tuple[Any, ...]


@dataclass
class Mutation:
    what: str  # one line for the test report
    path: str  # the field the error must name ("" for a file-level error)
    expect: str  # "valid" | "invalid" | "either"
    doc: Any = None  # the mutated document (made when needed), or None if `raw` is the bytes
    raw: bytes | None = None
    base: Any = None  # with `op`: the document before the mutation
    op: tuple[Any, ...] | None = None  # ("set", path, value) | ("del", path)

    def data(self) -> bytes:
        if self.raw is not None:
            return self.raw
        doc = self.doc
        if self.op is not None:
            doc = _set(self.base, *self.op[1:]) if self.op[0] == "set" else _delete(
                self.base, self.op[1])
        return (json.dumps(doc, indent=1, allow_nan=True) + "\n").encode()


@dataclass
class Node:
    path: Path_
    schema: dict[str, Any]
    required: bool
    nullable: bool


def _resolve(s: dict[str, Any], root: dict[str, Any]) -> dict[str, Any]:
    while "$ref" in s:
        s = root["$defs"][s["$ref"].split("/")[-1]]
    return s


def _pick(s: dict[str, Any], v: Any, root: dict[str, Any]) -> tuple[dict[str, Any], bool]:
    """The alternative of a union that `v` is an instance of, and whether null is allowed."""
    s = _resolve(s, root)
    alts = s.get("anyOf") or s.get("oneOf")
    if not alts:
        return s, False
    nullable = any(_resolve(a, root).get("type") == "null" for a in alts)
    alts = [_resolve(a, root) for a in alts if _resolve(a, root).get("type") != "null"]
    disc = s.get("discriminator")
    if disc and isinstance(v, dict):
        ref = disc["mapping"].get(v.get(disc["propertyName"]))
        if ref:
            return _resolve({"$ref": ref}, root), nullable
    if len(alts) == 1 and ("anyOf" in alts[0] or "oneOf" in alts[0]):  # Optional[a union]
        return _pick(alts[0], v, root)[0], nullable
    for a in alts:
        t = a.get("type")
        if (t == "object" and isinstance(v, dict)) or (t == "array" and isinstance(v, list)) or (
            t in ("number", "integer") and isinstance(v, (int, float)) and not isinstance(v, bool)
        ) or (t == "string" and isinstance(v, str)) or (t == "boolean" and isinstance(v, bool)):
            return a, nullable
    return alts[0], nullable


def nodes(doc: Any, root: dict[str, Any]) -> list[Node]:
    """Every field of `doc` with its schema; open mappings are leaves."""
    out: list[Node] = []

    def walk(v: Any, s: dict[str, Any], path: Path_, required: bool, nullable: bool) -> None:
        s, null2 = _pick(s, v, root)
        out.append(Node(path, s, required, nullable or null2))
        if isinstance(v, dict) and "properties" in s:
            req = set(s.get("required", []))
            for k, x in v.items():
                if k in s["properties"]:
                    walk(x, s["properties"][k], path + (k,), k in req, False)
        elif isinstance(v, dict) and isinstance(s.get("additionalProperties"), dict) and (
            s["additionalProperties"]
        ):
            for k, x in v.items():  # an entry of a mapping: deleting it may or may not matter
                walk(x, s["additionalProperties"], path + (k,), False, False)
        elif isinstance(v, list) and isinstance(s.get("items"), dict):
            for i, x in enumerate(v):
                walk(x, s["items"], path + (i,), True, False)

    walk(doc, root, (), True, False)
    return out


def _set(doc: Any, path: Path_, value: Any) -> Any:
    d = copy.deepcopy(doc)
    if not path:
        return value
    node = d
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    return d


def _delete(doc: Any, path: Path_) -> Any:
    d = copy.deepcopy(doc)
    node = d
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]
    return d


def _kind(s: dict[str, Any]) -> str:
    if "const" in s or "enum" in s:
        return "enum"
    t = s.get("type")
    if t == "string" and "pattern" in s:
        return "name"
    if t == "object" and "properties" not in s and not s.get("additionalProperties"):
        return "open"
    return {"number": "number", "integer": "integer", "string": "text", "boolean": "bool",
            "object": "object", "array": "array"}.get(t or "", "open")


NAN = float("nan")
BAD_NUMBERS: list[tuple[str, Any]] = [("'abc'", "abc"), ("NaN", NAN), ("Infinity", float("inf")),
                                      ("-Infinity", float("-inf")), ("1e308", 1e308),
                                      ("-1e308", -1e308), ("a list", []), ("true", True)]
BAD_NAMES = ["../outside/x", "/abs/path", "na\u00efve\u2603", "", "a" * 200, "x/../../y"]


def field_mutations(doc: Any, root: dict[str, Any], valid_deletions: set[str]) -> list[Mutation]:
    """The mutations of every field: wrong types, non-finite and huge numbers, bad names and
    enumerations, unknown keys, deleted keys."""
    muts: list[Mutation] = []
    for n in nodes(doc, root):
        p = ".".join(str(x) for x in n.path)
        k = _kind(n.schema)

        def put(label: str, value: Any, expect: str = "invalid", path: str = p,
                where: Path_ = n.path) -> None:
            muts.append(Mutation(f"{path} = {label}", path, expect, base=doc,
                                 op=("set", where, value)))

        if not n.path:
            muts.append(Mutation("top level a list", "", "invalid", doc=[doc]))
            continue
        if k in ("number", "integer"):
            for label, v in BAD_NUMBERS:
                put(label, v)
            if k == "integer":
                put("1.5", 1.5)
        elif k == "name":
            for v in BAD_NAMES:
                put(repr(v[:20]), v)
            put("7", 7)
        elif k == "enum":
            put("'medium'", "medium")
            put("3", 3)
        elif k == "text":
            put("unicode", "W\u00fcrfel \u2713 \u65e5\u672c", "valid")
            put("[]", [])
        elif k == "bool":
            put("'yes'", "yes")
            put("1", 1)
        elif k == "object":
            if "properties" in n.schema:
                put("+ unknown key", 1, path=p + ".bogus_key", where=n.path + ("bogus_key",))
            put("a list", [1])
        elif k == "array":
            put("an object", {})
            if n.schema.get("minItems", 0) > 0:
                put("[]", [])
        if not n.nullable and k != "open":
            put("null", None)
        if isinstance(n.path[-1], str):  # a key of a record or a mapping
            expect = "invalid" if n.required else (
                "valid" if p in valid_deletions else "either")
            muts.append(Mutation(f"delete {p}", p, expect, base=doc, op=("del", n.path)))
    return muts


def file_mutations(text: str, rng: random.Random) -> list[Mutation]:
    """Broken files: truncated, binary, latin-1, deeply nested, duplicate keys."""
    data = text.encode()
    muts = [Mutation(f"truncated at {c}", "", "invalid", raw=data[:c])
            for c in sorted(rng.sample(range(1, len(data) - 2), 6))]
    muts.append(Mutation("empty file", "", "invalid", raw=b""))
    noise = bytes(rng.randrange(256) for _ in range(512))
    muts.append(Mutation("binary", "", "invalid", raw=noise))
    muts.append(Mutation("latin-1 bytes", "", "invalid",
                         raw=data.replace(b'"schema"', b'"sch\xe9ma"', 1)))
    muts.append(Mutation("100000 nested brackets", "", "invalid", raw=b"[" * 100_000))
    muts.append(Mutation("a 5000-digit number", "", "invalid",
                         raw=b'{"schema": ' + b"9" * 5000 + b"}"))
    return muts


def duplicate_key(doc: Any, path: Path_, key: str) -> Mutation:
    """The entry `key` of the mapping at `path` written twice (the last would silently win)."""
    mark = "\u0000DUPLICATE\u0000"
    node = doc
    for p in path:
        node = node[p]
    pairs = list(node.items()) + [(key, node[key])]
    inner = "{" + ", ".join(f"{json.dumps(k)}: {json.dumps(v)}" for k, v in pairs) + "}"
    text = json.dumps(_set(doc, path, mark), indent=1).replace(json.dumps(mark), inner)
    where = ".".join(str(p) for p in path + (key,))
    return Mutation(f"duplicate key {where}", repr(key), "invalid", raw=text.encode())


def sample(muts: list[Mutation], n: int, rng: random.Random) -> list[Mutation]:
    """`n` of the mutations, every `valid` one kept (they are few)."""
    keep = [m for m in muts if m.expect == "valid"]
    rest = [m for m in muts if m.expect != "valid"]
    return keep + rng.sample(rest, min(len(rest), max(0, n - len(keep))))
