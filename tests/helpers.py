"""Helpers shared by the tests."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def random_states(robot, n, seed=0, velocity_scale=1.0):
    """``n`` seeded random (q, η) pairs."""
    rng = np.random.default_rng(seed)
    return [robot.random_state(rng, velocity_scale=velocity_scale) for _ in range(n)]


def along(robot, q, v, t):
    """The configuration reached from ``q`` moving with constant tree velocity ``v`` for ``t``."""
    return pin.integrate(robot.model, q, v * t)


def rel_err(a, b):
    """max |a - b| / max(1, max |b|)."""
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))
