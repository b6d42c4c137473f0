r"""The straightforward reference path the benchmark measures mmdyn against.

Plain numpy, one step at a time, no compiled kernels, nothing shared between calls:
build ``S(q)`` from the velocity maps, ``D̄ = SᵀMS`` (``pinocchio.crba``),
``C̄η + Ḡ = Sᵀ rnea(q, Sη, Ṡη)``, ``P = SᵀB``, solve with ``np.linalg.solve``; RK4 on the
tree coordinates with the torque held over the step.  It is the obvious implementation
of the same equations, so it serves twice: as the benchmark's baseline (a) and as the
independent reference the fast path must reproduce (tests: ≤ 1e-12).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..simulation.coordinates import TreeCoordinates

__all__ = ["StraightModel", "reference_run"]


@dataclass(frozen=True)
class _Terms:
    D: np.ndarray
    h: np.ndarray
    P: np.ndarray


class StraightModel:
    """``reduced(q, η)`` and ``eta_dot(q, η, τ)`` of ``robot``, the straightforward way."""

    def __init__(self, robot) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.reduction = robot.reduction
        self.B = robot.B

    def reduced(self, q: np.ndarray, eta: np.ndarray, *, coriolis_matrix: bool = False) -> _Terms:
        """D̄ = SᵀMS, h = Sᵀ rnea(q, Sη, Ṡη) and P = SᵀB at ``(q, η)`` (``coriolis_matrix`` is ignored)."""
        S = self.reduction.S(q)
        v = S @ eta
        M = pin.crba(self.model, self.data, q)
        h = S.T @ pin.rnea(self.model, self.data, q, v, self.reduction.Sdot_eta(q, eta))
        return _Terms(D=S.T @ M @ S, h=h, P=S.T @ self.B)

    def eta_dot(self, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """η̇ = D̄⁻¹(P τ - h), a dense solve."""
        t = self.reduced(q, eta)
        return np.linalg.solve(t.D, t.P @ tau - t.h)

    def v(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """v = S(q) η."""
        return self.reduction.S(q) @ eta


def reference_run(robot, controller, *, t_final: float, dt: float, q0: np.ndarray,
                  eta0: np.ndarray | None = None) -> dict:
    """The reference closed loop: controller sampled every step, RK4 with τ held.

    ``controller`` should use a :class:`StraightModel` (``model=``) so that nothing of the
    fast path is involved.  Returns ``{"t", "x", "eta", "tau"}`` arrays.
    """
    model = StraightModel(robot)
    coords = TreeCoordinates(robot)
    n = int(round(t_final / dt))
    nx = coords.nx
    s = np.concatenate([coords.from_q(np.asarray(q0, dtype=float)),
                        np.zeros(robot.n_eta) if eta0 is None else np.asarray(eta0, dtype=float)])  # fmt: skip
    X = np.empty((n + 1, len(s)))
    U = np.empty((n + 1, robot.nu))

    def rate(y: np.ndarray, tau: np.ndarray) -> np.ndarray:
        q = coords.to_q(y[:nx])
        return np.concatenate([coords.rates(y[:nx], model.v(q, y[nx:])), model.eta_dot(q, y[nx:], tau)])

    for k in range(n):
        t = k * dt
        q = coords.to_q(s[:nx])
        tau = np.asarray(controller(t, q, s[nx:]), dtype=float)
        X[k], U[k] = s, tau
        k1 = rate(s, tau)
        k2 = rate(s + 0.5 * dt * k1, tau)
        k3 = rate(s + 0.5 * dt * k2, tau)
        k4 = rate(s + dt * k3, tau)
        s = s + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    X[n] = s
    U[n] = np.asarray(controller(n * dt, coords.to_q(s[:nx]), s[nx:]), dtype=float)
    return {"t": np.arange(n + 1) * dt, "x": X[:, :nx], "eta": X[:, nx:], "tau": U}
