"""Shared fixtures: the robots are loaded once per test session (loading renders xacro)."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest

import mmdyn

# The sandbox's invariant, on every sandboxed xacro expansion of the suite (and of the CLI
# processes the tests start): each file the child's audit hook let it read lies inside the
# allowed roots, else UntrustedXacroError (mmdyn.description.urdf._audit).
os.environ["MMDYN_SANDBOX_AUDIT"] = "1"


@pytest.fixture(scope="session")
def diff():
    return mmdyn.load("diff")


@pytest.fixture(scope="session")
def omni():
    return mmdyn.load("omni")


@pytest.fixture(scope="session")
def omni_body():
    return mmdyn.load("omni", base_velocity="body")


@pytest.fixture(scope="session")
def tiago():
    with warnings.catch_warnings():
        # TIAGo's two antenna links have (1e-8-sized) non-PSD inertias, within mmdyn's rounding
        # tolerance (accepted without a warning); the filter keeps the fixture quiet regardless.
        warnings.simplefilter("ignore", mmdyn.MmdynWarning)
        return mmdyn.load("tiago")


@pytest.fixture(scope="session")
def robots(diff, omni, omni_body, tiago):
    return {"diff": diff, "omni": omni, "omni_body": omni_body, "tiago": tiago}


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


# --- CI's time budget, per part of the suite (printed at the end of every run) --------------
# Issue 28: the whole `.ci/run` (install, this suite, lint) within 10 minutes on the 2-core
# machine.  Each test file belongs to one part; a part's time is the sum of its tests' set-up,
# call and tear-down (session fixtures are charged to the first test that needs them).  The
# figures are printed, never enforced: a shared machine's timings are not a test verdict.
#: (part, seconds budgeted, file-name prefixes); the first match wins, the last part takes the rest
BUDGET: tuple[tuple[str, float, tuple[str, ...]], ...] = (
    ("docs site and gallery", 120.0, ("test_docs",)),
    ("real browser", 30.0, ("test_browser",)),
    ("robot zoo", 60.0, ("test_zoo",)),
    ("fuzzing and hostile input", 60.0, ("test_sandbox_hardening", "test_hostile_", "test_replay_leak")),
    ("install, wheel, startup", 45.0, ("test_install", "test_startup")),
    ("identification", 45.0, ("test_identification",)),
    ("figures and reproduce", 90.0, ("test_figure", "test_reproduce")),
    ("tests", 200.0, ("",)),
)
_SPENT: dict[str, float] = {}


def _part(nodeid: str) -> str:
    name = nodeid.split("::", 1)[0].rsplit("/", 1)[-1]
    return next(part for part, _, prefixes in BUDGET if name.startswith(prefixes))


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    part = _part(report.nodeid)
    _SPENT[part] = _SPENT.get(part, 0.0) + float(report.duration)


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:  # noqa: ARG001
    if not _SPENT:
        return
    tr = terminalreporter
    tr.section("time budget per part (seconds; printed, not enforced)")
    for part, budget, _ in BUDGET:
        spent = _SPENT.get(part, 0.0)
        mark = "ok" if spent <= budget else "OVER"
        tr.write_line(f"{part:28s} {spent:7.1f} / {budget:5.0f}  {mark}")
    total, budget = sum(_SPENT.values()), sum(b for _, b, _ in BUDGET)
    tr.write_line(f"{'all of pytest':28s} {total:7.1f} / {budget:5.0f}  {'ok' if total <= budget else 'OVER'}")
