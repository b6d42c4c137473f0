"""mmdyn bench's boundary-overhead lines (mmdyn.perf.overhead): a smoke run — every number is
there and finite; no time is asserted (the machine is shared)."""

from __future__ import annotations

import math

import mmdyn
from mmdyn.perf.bench import format_table
from mmdyn.perf.overhead import format_overhead, robot_overhead


def test_overhead_reports_each_public_call_against_its_compiled_evaluation():
    row = robot_overhead(mmdyn.load("diff"), number=3, rounds=1)
    assert row["compiled"] and row["robot"] == "diff"
    for key in ("eta_dot_us", "eta_dot_compiled_us", "reduced_us", "reduced_compiled_us"):
        assert math.isfinite(row[key]) and row[key] >= 0, key
    assert row["reduced_over_us"] == row["reduced_us"] - row["reduced_compiled_us"]
    text = format_overhead([row, {"robot": "generic", "compiled": False}])
    assert "diff: eta_dot" in text and "reduced" in text and "generic: no compiled path" in text
    assert "public call over its compiled evaluation" in format_table({"machine": "m", "cases": [], "overhead": [row]})
