r"""Derivatives of one simulation step: ``s_next = Φ(s, τ)`` of :class:`~.step.ZOHStep`.

The state is ``s = [x, η]`` (tree coordinates ``x``, nv entries, then the reduced
velocities; see :mod:`.step`), its rate ``ṡ = F(s, τ)``:

.. math:: \dot x = W(\theta)\,S(q)\,\eta, \qquad \dot\eta = f(q, \eta, \tau), \qquad q = \mathrm{to\_q}(x).

A change ``δx`` of the tree coordinates is the tangent change ``δq = W(θ)⁻¹ δx`` of
Pinocchio's configuration (``W⁻¹ = blockdiag(R(θ)ᵀ, I)``: world-frame base displacement
to the body frame, angles as they are), so the state-rate Jacobians are

.. math::

    \frac{\partial \dot x}{\partial x} = W\,\frac{\partial (S\eta)}{\partial q}\,W^{-1}
        + \Bigl(\frac{dW}{d\theta} v\Bigr) e_\theta^T, \quad
    \frac{\partial \dot x}{\partial \eta} = W S, \quad
    \frac{\partial \dot\eta}{\partial x} = \frac{\partial f}{\partial q} W^{-1}, \quad
    \frac{\partial \dot\eta}{\partial \eta} = \frac{\partial f}{\partial \eta}, \quad
    \frac{\partial \dot\eta}{\partial \tau} = \frac{\partial f}{\partial \tau}

(``∂f/∂·`` from :meth:`MobileManipulator.eta_dot_derivatives`), and the step's are the
chain rule through the four RK4 stages with ``τ`` held (zero-order hold):
``k_i = F(s + c_i h k_{i-1}, τ)``, ``∂k_i = J_i (I + c_i h ∂k_{i-1})`` (+ ``B_i`` for τ),
``∂s_next = I + h/6 (∂k_1 + 2∂k_2 + 2∂k_3 + ∂k_4)``.  The stage values are the step's
own (``s_next`` is bit-for-bit what :class:`~.step.ZOHStep` returns).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..exceptions import DimensionError, InvalidArgumentError, UnsupportedOperationError
from ..reduction.derivatives import ReducedDerivatives
from .step import StateRate

if TYPE_CHECKING:
    from ..fast import FastZOHStep
    from .step import ZOHStep

__all__ = ["StepDerivatives", "StepJacobians"]


@dataclass(frozen=True)
class StepJacobians:
    """One step ``s_next = Φ(s, τ)`` and its Jacobians (state order ``[x, η]``)."""

    s_next: np.ndarray  #: (nx + nη,)
    ds: np.ndarray  #: (nx + nη, nx + nη) ∂s_next/∂s
    dtau: np.ndarray  #: (nx + nη, nu) ∂s_next/∂τ


class StepDerivatives:
    """Jacobians of a zero-order-hold RK4 step (a :class:`~.step.ZOHStep`, or a
    :class:`mmdyn.fast.FastZOHStep`: the same step, compiled).

    The plant (``step.rate.plant``) must provide ``eta_dot_derivatives(q, eta, tau)``, as a
    :class:`~mmdyn.MobileManipulator` does.
    """

    def __init__(self, step: ZOHStep | FastZOHStep) -> None:
        rate = getattr(step, "rate", None)
        if rate is None:
            robot = getattr(step, "robot", None)
            if robot is None or not hasattr(step, "dt"):
                raise InvalidArgumentError(
                    f"StepDerivatives needs a ZOHStep (or FastZOHStep); got {type(step).__name__}: pass the "
                    f"simulation's step, e.g. ZOHStep(StateRate(robot), dt)"
                )
            rate = StateRate(robot)
        plant = rate.plant
        if not callable(getattr(plant, "eta_dot_derivatives", None)):
            raise UnsupportedOperationError(
                f"the step's plant ({type(plant).__name__}) has no eta_dot_derivatives(q, eta, tau): "
                f"step derivatives need a plant with analytic derivatives, such as a MobileManipulator "
                f"(a printed paper model or a custom plant has none)"
            )
        self.step = step
        self.rate = rate
        self.dt = float(step.dt)
        self.robot = rate.robot
        self.plant = plant
        self.nx, self.n_eta = rate.nx, rate.n_eta
        self.n = self.nx + self.n_eta
        self.nu = self.robot.nu
        self._kin = ReducedDerivatives(self.robot.dynamics)

    def rate_jacobians(self, s: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(ṡ, ∂ṡ/∂s, ∂ṡ/∂τ)`` at one state (``ṡ`` exactly the step's ``rate(s, τ)``)."""
        s = np.asarray(s, dtype=float)
        tau = np.asarray(tau, dtype=float)
        if s.shape != (self.n,):
            raise DimensionError(f"s must have shape ({self.n},) = [x (nv), η (n_eta)], got {s.shape}")
        sdot = self.rate(s, tau)
        nx = self.nx
        x, eta = s[:nx], s[nx:]
        q = self.rate.coords.to_q(x)
        fd = self.plant.eta_dot_derivatives(q, eta, tau)
        S, dv = self._kin.kinematics(q, eta)
        v = S @ eta
        c, sn = np.cos(x[2]), np.sin(x[2])
        J = np.empty((self.n, self.n))
        # ∂ẋ/∂x = W (∂v/∂q) W⁻¹ + (dW/dθ v) e_θᵀ
        Jxx = np.zeros((nx, nx))
        if dv:
            for j, col in dv.items():
                Jxx[:, j] = col
            _left_W(Jxx, c, sn)
            _right_Winv(Jxx, c, sn)
        Jxx[0, 2] += -sn * v[0] - c * v[1]
        Jxx[1, 2] += c * v[0] - sn * v[1]
        J[:nx, :nx] = Jxx
        WS = S.copy()
        _left_W(WS, c, sn)
        J[:nx, nx:] = WS
        Jex = fd.dq.copy()
        _right_Winv(Jex, c, sn)
        J[nx:, :nx] = Jex
        J[nx:, nx:] = fd.deta
        Jt = np.zeros((self.n, self.nu))
        Jt[nx:] = fd.dtau
        return sdot, J, Jt

    def __call__(self, s: np.ndarray, tau: np.ndarray) -> StepJacobians:
        """``s_next`` and ``∂s_next/∂s``, ``∂s_next/∂τ`` for one step of ``dt``."""
        h = self.dt
        s = np.asarray(s, dtype=float)
        eye = np.eye(self.n)
        k1, J1, B1 = self.rate_jacobians(s, tau)
        k2, J2, B2 = self.rate_jacobians(s + 0.5 * h * k1, tau)
        k3, J3, B3 = self.rate_jacobians(s + 0.5 * h * k2, tau)
        k4, J4, B4 = self.rate_jacobians(s + h * k3, tau)
        d1s, d1t = J1, B1
        d2s, d2t = J2 @ (eye + 0.5 * h * d1s), 0.5 * h * (J2 @ d1t) + B2
        d3s, d3t = J3 @ (eye + 0.5 * h * d2s), 0.5 * h * (J3 @ d2t) + B3
        d4s, d4t = J4 @ (eye + h * d3s), h * (J4 @ d3t) + B4
        s_next = s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        ds = eye + (h / 6.0) * (d1s + 2.0 * d2s + 2.0 * d3s + d4s)
        dtau = (h / 6.0) * (d1t + 2.0 * d2t + 2.0 * d3t + d4t)
        return StepJacobians(s_next=s_next, ds=ds, dtau=dtau)


def _left_W(A: np.ndarray, c: float, s: float) -> None:
    """A ← W(θ) A in place (rotate the first two rows to the world frame)."""
    r0, r1 = A[0].copy(), A[1]
    A[0] = c * r0 - s * r1
    A[1] = s * r0 + c * r1


def _right_Winv(A: np.ndarray, c: float, s: float) -> None:
    """A ← A W(θ)⁻¹ in place (W⁻¹ = blockdiag(R(θ)ᵀ, I) acting on the first two columns)."""
    c0, c1 = A[:, 0].copy(), A[:, 1].copy()
    A[:, 0] = c * c0 - s * c1
    A[:, 1] = s * c0 + c * c1
