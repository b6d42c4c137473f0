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
