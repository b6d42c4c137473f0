r"""The straightforward reference path the benchmark measures mmdyn against.

Plain numpy, one step at a time, no compiled kernels, nothing shared between calls: the
reduced dynamics' plain reference (:func:`mmdyn.reduction.reduced.plain_terms`: build
``S(q)`` from the velocity maps, ``D̄ = SᵀMS``, ``C̄η + Ḡ = Sᵀ rnea(q, Sη, Ṡη)``, ``P = SᵀB``),
solved with ``np.linalg.solve`` (:func:`~mmdyn.reduction.reduced.plain_eta_dot`); the plain
RK4 step with the torque held over it (:class:`mmdyn.simulation.ZOHStep`, on
:func:`mmdyn.simulation.rk4_step`) on the tree coordinates.  It is the obvious
implementation of the same equations, so it serves twice: as the benchmark's baseline (a)
and as the independent reference the fast path must reproduce (tests: ≤ 1e-12).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..reduction.reduced import PlainTerms, plain_eta_dot, plain_terms
from ..simulation.coordinates import TreeCoordinates
from ..simulation.step import ZOHStep

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["StraightModel", "reference_run"]


class StraightModel:
    """``reduced(q, η)`` and ``eta_dot(q, η, τ)`` of ``robot``, the straightforward way."""

    def __init__(self, robot: MobileManipulator) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.reduction = robot.reduction
        self.B = robot.B

    def reduced(self, q: np.ndarray, eta: np.ndarray, *, coriolis_matrix: bool = False) -> PlainTerms:
        """D̄ = SᵀMS, h = C̄η + Ḡ = Sᵀ rnea(q, Sη, Ṡη) and P = SᵀB at ``(q, η)`` (:func:`plain_terms`;
        ``coriolis_matrix`` is ignored)."""
        return plain_terms(self.model, self.data, self.reduction, self.B, q, eta)

    def eta_dot(self, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """η̇ = D̄⁻¹(P τ - h), a dense solve (:func:`plain_eta_dot`)."""
        return plain_eta_dot(self.reduced(q, eta), tau)

    def v(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """v = S(q) η."""
        return self.reduction.S(q) @ eta


def reference_run(
    robot: MobileManipulator,
    controller: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    *,
    t_final: float,
    dt: float,
    q0: np.ndarray,
    eta0: np.ndarray | None = None,
) -> dict:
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

    step = ZOHStep(rate, dt)
    for k in range(n):
        t = k * dt
        q = coords.to_q(s[:nx])
        tau = np.asarray(controller(t, q, s[nx:]), dtype=float)
        X[k], U[k] = s, tau
        s = step(s, tau)
    X[n] = s
    U[n] = np.asarray(controller(n * dt, coords.to_q(s[:nx]), s[nx:]), dtype=float)
    return {"t": np.arange(n + 1) * dt, "x": X[:, :nx], "eta": X[:, nx:], "tau": U}
