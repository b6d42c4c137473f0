"""Lazy package attributes, so that ``mmdyn --help`` and ``mmdyn --version`` import neither
numpy nor Pinocchio (PEP 562).

A package calls :func:`lazy_exports` with ``{submodule: (names…)}`` instead of
``from .submodule import names…``; each name is imported on first access
(``mmdyn.load``, ``from mmdyn.viz import save_replay``) and then cached on the package.
Subpackages and submodules not listed are imported on attribute access too
(``mmdyn.reduction``), as they were when the package imported everything eagerly.

A function named like its module (``mmdyn.sweep.tune``, ``mmdyn.viz.view``) stays the
package attribute when that module is imported by another route — the binding
``from .tune import tune`` used to give.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from collections.abc import Iterable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


class _LazyPackage(types.ModuleType):
    def __setattr__(self, name: str, value: Any) -> None:
        exports = self.__dict__.get("_lazy_exports", {})
        if (isinstance(value, types.ModuleType) and name in exports
                and value.__name__ == f"{self.__name__}.{name}" and hasattr(value, name)):  # fmt: skip
            value = getattr(value, name)
        super().__setattr__(name, value)

    def __getattr__(self, name: str) -> Any:
        exports = self.__dict__.get("_lazy_exports", {})
        if name in exports:
            value = getattr(importlib.import_module(exports[name], self.__name__), name)
            super().__setattr__(name, value)
            return value
        if not name.startswith("__") and importlib.util.find_spec(f"{self.__name__}.{name}") is not None:
            return importlib.import_module(f"{self.__name__}.{name}")
        raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self.__dict__.get("_lazy_exports", {})))


def lazy_exports(package: str, table: Mapping[str, Iterable[str]]) -> None:
    """Make ``package`` (its ``__name__``) import each name of ``table[".submodule"]`` from
    that submodule on first access."""
    module = sys.modules[package]
    module.__class__ = _LazyPackage
    module.__dict__["_lazy_exports"] = {name: sub for sub, names in table.items() for name in names}
