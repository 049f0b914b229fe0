"""Noise profile (schema vftwin-noise/1): distributions of the twin's physical parameters."""


from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BeforeValidator, Field, create_model, model_validator
from pydantic_core import PydanticCustomError

from vftwin.schemas.base import Flag, FreeText, Record, _number, number
from vftwin.schemas.noise_parameters import NOISE_PARAMETERS

NOISE_SCHEMA = "vftwin-noise/1"
VALUE_MAX = 1e6
Value = number("", lo=-VALUE_MAX, hi=VALUE_MAX, doc="the parameter's unit (m, rad, or a factor)")
_one = _number("", -VALUE_MAX, VALUE_MAX, False, False)


def _value_or_vector(v: Any) -> Any:
    if isinstance(v, list):
        if len(v) != 3:
            raise PydanticCustomError("vftwin", "expected a number or a list of 3 numbers, "
                                      "got a list of {n}", {"n": len(v)})
        return [_one(x) for x in v]
    return _one(v)


ValueOrVector = Annotated[
    float | list[float], BeforeValidator(_value_or_vector),
    Field(description="a number, or 3 numbers for grasp_offset (unit of the parameter)")]


class _Dist(Record):
    relative: Flag = Field(False, description="multiply the nominal value")
    clip: Annotated[list[Value], Field(min_length=2, max_length=2)] | None = None

    @model_validator(mode="after")
    def _valid(self) -> Any:
        if self.clip is not None and self.clip[0] > self.clip[1]:
            raise ValueError("clip must be [low, high] with low <= high")
        why = self._why()
        if why is not None:
            raise ValueError(why)
        return self

    def _why(self) -> str | None:
        """What is wrong with the distribution's own numbers (None: nothing)."""
        return None


class Const(_Dist):
    dist: Literal["const"]
    value: ValueOrVector


class Uniform(_Dist):
    dist: Literal["uniform"]
    low: ValueOrVector
    high: ValueOrVector

    def _why(self) -> str | None:
        bad = np.any(np.asarray(self.low) > np.asarray(self.high))
        return "uniform needs low <= high" if bad else None


class Normal(_Dist):
    dist: Literal["normal"]
    mean: ValueOrVector
    std: ValueOrVector

    def _why(self) -> str | None:
        std = self.std if isinstance(self.std, list) else [self.std]
        return "normal needs std >= 0" if any(s < 0 for s in std) else None


Distribution = Annotated[Const | Uniform | Normal, Field(discriminator="dist")]


# one optional distribution per parameter of the one declaration (vftwin.schemas.noise_parameters)
NoiseParams: type[Record] = create_model(
    "NoiseParams", __base__=Record, __module__=__name__,
    **{p.name: (Distribution | None, Field(None, description=p.described))
       for p in NOISE_PARAMETERS})


class NoiseFile(Record):
    schema_: Literal["vftwin-noise/1"] = Field(alias="schema")
    name: Annotated[str, Field(min_length=1, max_length=128)]
    description: FreeText = ""
    params: NoiseParams = Field(default_factory=NoiseParams)


__all__ = ["NOISE_SCHEMA", "NoiseFile", "NoiseParams", "Distribution"]
