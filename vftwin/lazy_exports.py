"""A package's names imported on first use: the package's `__getattr__` (PEP 562) finds each
exported name in the module that defines it, so importing one light module of the package
(`vftwin.schemas.hand`, `vftwin.campaign.gate`, `vftwin.control.settings`) loads none of the
others."""

from __future__ import annotations

import sys
from collections.abc import Callable
from importlib import import_module
from typing import Any


def lazy_exports(package: str, homes: dict[str, str]) -> Callable[[str], Any]:
    """The `__getattr__` of `package` exporting each name of `homes` (name -> the module of
    the package that defines it); a name once imported stays in the package's namespace."""

    def __getattr__(name: str) -> Any:
        if name not in homes:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(f"{package}.{homes[name]}"), name)
        setattr(sys.modules[package], name, value)
        return value

    return __getattr__
