"""mmdyn bench's boundary-overhead lines (mmdyn.perf.overhead): a smoke run — every number is
there and finite; no time is asserted (the machine is shared)."""

from __future__ import annotations

import math

import mmdyn
from mmdyn.perf.bench import format_table
from mmdyn.perf.overhead import format_overhead, robot_overhead


def test_overhead_reports_each_public_call_against_its_compiled_evaluation():
    row = robot_overhead(mmdyn.load("diff"), number=3, rounds=1, new_states=3)
    assert row["compiled"] and row["robot"] == "diff"
    for prefix in ("", "new_"):
        for key in ("eta_dot_us", "eta_dot_compiled_us", "reduced_us", "reduced_compiled_us"):
            assert math.isfinite(row[prefix + key]) and row[prefix + key] > 0, prefix + key
        for name in ("eta_dot", "reduced"):  # one round: its difference is the best times' difference
            over = row[f"{prefix}{name}_us"] - row[f"{prefix}{name}_compiled_us"]
            assert row[f"{prefix}{name}_over_us"] == over
    text = format_overhead([row, {"robot": "generic", "compiled": False}])
    assert "diff (same state): eta_dot" in text and "diff (new states): eta_dot" in text
    assert "reduced" in text and "generic: no compiled path" in text
    assert "public call over its compiled evaluation" in format_table({"machine": "m", "cases": [], "overhead": [row]})
