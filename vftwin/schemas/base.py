"""Building blocks of every file schema: a strict record base and typed, unit-carrying numbers.

Every number is finite (NaN, Infinity and values past the range are refused) and carries its
unit in the field's description, so the generated JSON Schema says what a lab's tool must
write and the error message says what was expected.
"""


import math
import re
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, JsonValue, Strict
from pydantic_core import PydanticCustomError

REPR_MAX = 40  # characters of an offending value quoted in an error message


def shown(v: Any) -> str:
    """A short, one-line quote of a value for an error message (never the whole of it)."""
    if isinstance(v, dict):
        return "an object"
    if isinstance(v, list):
        return "a list"
    if v is None:
        return "null"
    if hasattr(v, "json_literal"):  # storage.NonFinite: a NaN/Infinity literal in the file
        return str(v.json_literal)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and not math.isfinite(v):
        return "NaN" if math.isnan(v) else ("Infinity" if v > 0 else "-Infinity")
    r = repr(v)
    return r if len(r) <= REPR_MAX else r[: REPR_MAX - 5] + "...'" + f" ({len(r)} chars)"


class Record(BaseModel):
    """A typed record of a file: unknown keys are an error, fields are assigned as typed."""

    model_config = ConfigDict(extra="forbid", frozen=False, populate_by_name=True, defer_build=True)

    def to_json(self) -> dict[str, Any]:
        """The record as its file holds it: the keys it was read or built with (None
        included when given), by their file names (aliases)."""
        return self.model_dump(mode="json", by_alias=True, exclude_unset=True)


class OpenRecord(BaseModel):
    """A record that keeps keys it does not declare (free-form annotations of a writer)."""

    model_config = ConfigDict(extra="allow", defer_build=True)


UNIT_WORDS = {"m": "metres", "kg": "kilograms", "rad": "radians", "s": "seconds",
              "N": "newtons", "deg": "degrees", "mm": "millimetres"}


def _number(unit: str, lo: float | None, hi: float | None, lo_open: bool, integer: bool,
            noun: str = ""):
    what = noun or ("an integer" if integer else "a finite number")
    of = f" of {UNIT_WORDS.get(unit, unit)}" if unit and not noun else ""
    rng = []
    if lo is not None:
        rng.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        rng.append(f"<= {hi:g}")
    expected = f"{what}{of}" + (f" {' and '.join(rng)}" if rng else "")

    def check(v: Any) -> Any:
        ok_type = isinstance(v, int) if integer else isinstance(v, (int, float))
        if isinstance(v, bool) or not ok_type or (isinstance(v, float) and not math.isfinite(v)):
            raise PydanticCustomError("vftwin", "expected {e}, got {g}", {"e": expected,
                                                                         "g": shown(v)})
        x = float(v)
        if (lo is not None and (x <= lo if lo_open else x < lo)) or (hi is not None and x > hi):
            raise PydanticCustomError("vftwin", "expected {e}, got {g}", {"e": expected,
                                                                         "g": shown(v)})
        return v

    return check


def number(unit: str = "", *, lo: float | None = None, hi: float | None = None,
           lo_open: bool = False, doc: str = "", noun: str = "") -> Any:
    """A finite float type with its unit and range, for annotations."""
    kw: JsonMap = {}
    if lo is not None:
        kw["gt" if lo_open else "ge"] = lo
    if hi is not None:
        kw["le"] = hi
    desc = "; ".join(x for x in (doc, f"unit: {unit}" if unit else "") if x)
    return Annotated[float, Field(allow_inf_nan=False, description=desc or None, **kw),
                     BeforeValidator(_number(unit, lo, hi, lo_open, False, noun))]


def integer(*, lo: int | None = None, hi: int | None = None, doc: str = "") -> Any:
    kw: JsonMap = {}
    if lo is not None:
        kw["ge"] = lo
    if hi is not None:
        kw["le"] = hi
    return Annotated[int, Field(description=doc or None, **kw),
                     BeforeValidator(_number("", lo, hi, False, True))]


LENGTH_MAX = 10.0  # m: nothing a hand can hold is larger
# Units
Metres = number("m", lo=-LENGTH_MAX, hi=LENGTH_MAX)
PositiveMetres = number("m", lo=0.0, hi=LENGTH_MAX, lo_open=True)
NonNegMetres = number("m", lo=0.0, hi=LENGTH_MAX)
Kilograms = number("kg", lo=0.0, hi=1000.0, lo_open=True)
Friction = number("friction coefficient", lo=0.0, hi=100.0, lo_open=True)
Radians = number("rad", lo=-2 * math.pi, hi=2 * math.pi)
HalfTurn = number("rad", lo=-math.pi, hi=math.pi)
Unitless = number("", lo=-1e9, hi=1e9)
Direction = number("", lo=-1.0 - 1e-9, hi=1.0 + 1e-9, doc="component of a direction",
                   noun="a direction component (a finite number)")
Seconds = number("s", lo=0.0, hi=1e9)
Fraction = number("", lo=0.0, hi=1.0 + 1e-9)

NAME_CHARS = "lower-case letters, digits, '_' and '-', starting with a letter or digit"
NAME_PATTERN = r"^[a-z0-9][a-z0-9_\-]*$"
NAME_RE = re.compile(NAME_PATTERN)
NAME_MAX = 64
# Region names and face ids: also upper-case letters.
LABEL_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_\-]*$"
LABEL_RE = re.compile(LABEL_PATTERN)
LABEL_CHARS = "letters, digits, '_' and '-', starting with a letter or digit"


def _named(pattern: re.Pattern[str], chars: str, what: str):
    def check(v: Any) -> Any:
        if not isinstance(v, str) or len(v) > NAME_MAX or not pattern.match(v):
            raise PydanticCustomError(
                "vftwin", "expected {w} of {c} (at most {n}), got {g}",
                {"w": what, "c": chars, "n": NAME_MAX, "g": shown(v)})
        return v

    return check


Name = Annotated[str, Field(pattern=NAME_PATTERN, max_length=NAME_MAX),
                 BeforeValidator(_named(NAME_RE, NAME_CHARS, "a name"))]
Label = Annotated[str, Field(pattern=LABEL_PATTERN, max_length=NAME_MAX),
                  BeforeValidator(_named(LABEL_RE, LABEL_CHARS, "a label"))]
FreeText = Annotated[str, Field(max_length=1_000_000)]

Flag = Annotated[bool, Strict()]  # true or false, not 1 or "yes"
JsonMap = dict[str, JsonValue]  # an open mapping of JSON values (no NaN literals)

Side = Literal["left", "right"]
Pad = Literal["high", "low"]
Control = Literal["position", "torque"]

Point2 = Annotated[list[Metres], Field(min_length=2, max_length=2)]
Point3 = Annotated[list[Metres], Field(min_length=3, max_length=3)]
Vector3 = Annotated[list[Direction], Field(min_length=3, max_length=3)]


def schema_id(kind: str, version: int = 1) -> str:
    return f"vftwin-{kind}/{version}"
