"""Performance: the benchmark (``mmdyn bench``, ``scripts/bench.py``) and its reference path."""

from .._lazy import lazy_exports

lazy_exports(__name__, {
    ".bench": ("format_table", "run_bench"),
    ".reference": ("StraightModel", "reference_run"),
})  # fmt: skip

__all__ = ["StraightModel", "format_table", "reference_run", "run_bench"]
