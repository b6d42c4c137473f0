"""The cases' names and one-line titles (from :mod:`mmdyn.cases.registry`, which imports
no numpy), so that ``mmdyn reproduce --help`` lists them without importing numpy or Pinocchio."""

from __future__ import annotations

from ..cases.registry import titles

__all__ = ["CASE_TITLES"]

#: case name → one-line title (the order of :data:`mmdyn.reproduce.CASES`).
CASE_TITLES = titles()
