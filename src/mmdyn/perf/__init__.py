"""Performance: the benchmark (``mmdyn bench``, ``scripts/bench.py``) and its reference path."""

from .bench import format_table, run_bench
from .reference import StraightModel, reference_run

__all__ = ["StraightModel", "format_table", "reference_run", "run_bench"]
