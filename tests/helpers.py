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


def energy_drift(robot, q0, eta0, t_end, dt):
    """max |E(t) − E(0)| / T(0) over an unforced RK4 run of ``t_end`` s at step ``dt``
    (zero torque; E = kinetic + potential): the reduced dynamics conserve energy, so this
    drift is the integrator's, O(dt⁴)."""
    from mmdyn.simulation import TreeCoordinates, rk4_step

    coords = TreeCoordinates(robot)
    n = coords.nx
    tau = np.zeros(robot.nu)

    def f(s):
        q = coords.to_q(s[:n])
        return np.concatenate([coords.rates(s[:n], robot.v(q, s[n:])), robot.eta_dot(q, s[n:], tau)])

    s = np.concatenate([coords.from_q(q0), eta0])
    E0 = sum(robot.energy(q0, eta0))
    T0 = robot.energy(q0, eta0)[0]
    drift = 0.0
    for _ in range(int(round(t_end / dt))):
        s = rk4_step(f, s, dt)
        q = coords.to_q(s[:n])
        drift = max(drift, abs(sum(robot.energy(q, s[n:])) - E0))
    return drift / T0
