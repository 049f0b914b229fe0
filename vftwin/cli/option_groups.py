"""Options several commands share, declared once: a dataclass whose fields are typer options
(each annotated with its `typer.Option`, with its default). A command decorated with
`grouped` takes one parameter annotated with such a class; typer sees the class's fields as
the command's options in its place, and the command gets them back as one record:

    @dataclass
    class StudyOptions:
        trials: TrialsOpt = None
        seed: SeedOpt = None

    @app.command("sweep")
    @grouped
    def sweep(out: OutOpt = Path("sweep"), *, study: StudyOptions) -> None:
        ... study.trials ...
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import typing
from collections.abc import Callable
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])


def grouped(fn: F) -> F:
    """`fn` with each parameter of an option-group class replaced by the class's fields."""
    hints = typing.get_type_hints(fn, include_extras=True)
    params: list[inspect.Parameter] = []
    groups: dict[str, tuple[type, list[str]]] = {}
    for p in inspect.signature(fn).parameters.values():
        kind = hints.get(p.name)
        if not (isinstance(kind, type) and dataclasses.is_dataclass(kind)):
            params.append(p.replace(annotation=hints.get(p.name, p.annotation)))
            continue
        own = typing.get_type_hints(kind, include_extras=True)
        fields = dataclasses.fields(kind)
        groups[p.name] = (kind, [f.name for f in fields])
        params += [
            inspect.Parameter(
                f.name, inspect.Parameter.KEYWORD_ONLY, annotation=own[f.name], default=f.default
            )
            for f in fields
        ]

    @functools.wraps(fn)
    def command(*args: Any, **kwargs: Any) -> Any:
        for name, (kind, names) in groups.items():
            kwargs[name] = kind(**{n: kwargs.pop(n) for n in names})
        return fn(*args, **kwargs)

    command.__signature__ = inspect.Signature(params)  # type: ignore[attr-defined]
    command.__annotations__ = {p.name: p.annotation for p in params}
    return command  # type: ignore[return-value]
