"""mmdyn bench's boundary-overhead lines (mmdyn.perf.overhead): a smoke run — every number is
there and finite; no time is asserted (the machine is shared)."""

from __future__ import annotations

import json
import math

import numpy as np

import mmdyn
from mmdyn.perf.bench import format_table
from mmdyn.perf.overhead import format_overhead, robot_overhead, unprotected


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


def test_overhead_reports_the_thread_safety_on_eta_dot_against_the_unprotected_call():
    """The bench's thread-safety line and JSON keys (their values are not asserted: no timed tests)."""
    row = robot_overhead(mmdyn.load("omni"), number=3, rounds=1, new_states=3)
    for prefix in ("", "new_"):
        assert math.isfinite(row[prefix + "threads_over_us"]), prefix
        assert math.isfinite(row[prefix + "eta_dot_unprotected_us"]) and row[prefix + "eta_dot_unprotected_us"] > 0
    assert "threads_over_us" in json.loads(json.dumps(row))  # (bench --json writes the rows as they are)
    text = format_overhead([row])
    assert "omni: thread safety on eta_dot (per-thread state, against the unprotected call" in text
    assert "thread safety on eta_dot" in format_table({"machine": "m", "cases": [], "overhead": [row]})


def test_the_unprotected_twin_runs_the_same_code_on_its_own_state():
    robot = mmdyn.load("diff")
    twin = unprotected(robot)
    assert twin.compiled is not robot.compiled and twin.compiled.layout is robot.compiled.layout
    assert type(twin.compiled._per_thread).__name__ == "Shared"
    q, eta = robot.random_state(np.random.default_rng(3), velocity_scale=0.3)
    tau = np.linspace(-1.0, 1.0, robot.nu)
    assert twin.eta_dot(q, eta, tau).tobytes() == robot.eta_dot(q, eta, tau).tobytes()
    assert twin.compiled.scratch() is not robot.compiled.scratch()
