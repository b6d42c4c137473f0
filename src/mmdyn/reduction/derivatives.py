r"""Analytic derivatives of the reduced forward dynamics ``η̇ = f(q, η, τ)``.

The reduced equations of :mod:`.reduced` are, with ``v = S(q) η`` and
``v̇ = S(q) η̇ + c(q, η)``, ``c = Ṡ(q, η) η``,

.. math::

    g(q, \eta, \dot\eta, \tau) = S(q)^T\,\bigl[\mathrm{rnea}(q,\, S\eta,\, S\dot\eta + c) - B\tau\bigr] = 0,
    \qquad \partial g/\partial\dot\eta = S^T M S = \bar D,

so ``∂η̇/∂x = -D̄⁻¹ ∂g/∂x`` for ``x ∈ {q, η, τ}``.  Pinocchio's
``computeRNEADerivatives(q, v, a)`` gives ``∂rnea/∂q`` (tangent coordinates),
``∂rnea/∂v`` and ``M``; the chain rule adds the terms through S(q) and c(q, η):

.. math::

    \partial g/\partial q_j = (\partial_j S)^T r
        + S^T\bigl[\partial_q \mathrm{rnea}\, e_j + \partial_v \mathrm{rnea}\,(\partial_j S\,\eta)
        + M\,(\partial_j S\,\dot\eta + \partial_j c)\bigr],

    \partial g/\partial\eta = S^T\bigl[\partial_v \mathrm{rnea}\, S + M\,\partial_\eta c\bigr],
    \qquad \partial g/\partial\tau = -S^T B = -P,

where ``r = rnea(q, v, v̇) - Bτ`` is **not** zero at the solution (it is the constraint
force ``Aᵀλ``; only ``Sᵀr`` vanishes), so the ``(∂_j S)ᵀ r`` term matters.

Conventions: ``∂f/∂q`` has ``nv`` columns, the tangent directions of Pinocchio's
configuration manifold — column ``j`` is ``d/dε f(integrate(model, q, ε e_j), η, τ)`` at
ε = 0: for the planar root ``[v_x, v_y, ω]`` in the **body frame**, for a continuous joint
its angle.  Every tree direction has a column, those of wheels and closed-loop passive
joints included (f is defined on the whole tree manifold; an admissible motion
``δq = S(q) δη`` combines them).  ``∂f/∂η`` is ``(n_η, n_η)`` in ``Reduction.names`` order,
``∂f/∂τ = D̄⁻¹ P`` is ``(n_η, n_u)`` in the actuators' order.

The derivatives of S and ``Ṡη`` come from each velocity map's :meth:`~.maps.VelocityMap.dS_dq`
and :meth:`~.maps.VelocityMap.dSdot_eta` — analytic for every built-in map (zero for the
constant ones; ``S = S₀ R_b(θ)`` for a world-frame omni base).  A map that returns ``None``
(no analytic form) is differentiated by central finite differences on the manifold, step
:data:`FD_EPS` (truncation error ~ ε², round-off ~ 1e-16/ε: about 1e-10 relative).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import scipy.linalg

from ..dynamics import check_configuration, check_vector
from ..exceptions import MmdynError
from .reduced import ReducedDynamics

__all__ = ["FD_EPS", "ForwardDerivatives", "ReducedDerivatives"]

#: Step of the central finite difference used for velocity maps with no analytic derivative.
FD_EPS = 1e-6


@dataclass(frozen=True)
class ForwardDerivatives:
    """``η̇ = f(q, η, τ)`` and its Jacobians at one state (SI units)."""

    eta_dot: np.ndarray  #: (nη,) f(q, η, τ)
    dq: np.ndarray  #: (nη, nv) ∂f/∂q, tangent coordinates (pinocchio.integrate)
    deta: np.ndarray  #: (nη, nη) ∂f/∂η
    dtau: np.ndarray  #: (nη, nu) ∂f/∂τ = D̄⁻¹ P


class ReducedDerivatives:
    """Analytic ``∂f/∂q``, ``∂f/∂η``, ``∂f/∂τ`` of :meth:`ReducedDynamics.eta_dot`.

    Args:
        dynamics: the reduced model (``robot.dynamics``).
        fd_eps: finite-difference step for velocity maps without analytic derivatives.
    """

    def __init__(self, dynamics: ReducedDynamics, *, fd_eps: float = FD_EPS):
        self.dynamics = dynamics
        self.model = dynamics.model
        self.data = self.model.createData()
        self.reduction = dynamics.reduction
        self.B = dynamics.B
        self.fd_eps = float(fd_eps)
        red = self.reduction
        self.nv, self.n_eta = red.nv, red.n_eta
        #: the maps whose S depends on q: (map, its η columns)
        self._varying = [(m, cols) for m, cols in zip(red.maps, red._eta_idx) if not m.constant]
        self._S_const = red.S(None) if red.constant else None

    # -------------------------------------------------------------- kinematic terms
    def S_derivatives(self, q: np.ndarray, eta: np.ndarray):
        """``(dS, dc_dq, dc_deta)`` at ``(q, η)`` (no input checks).

        ``dS``: ``{j: ∂S/∂q_j}`` ((nv, nη) arrays, only the tangent directions S depends
        on); ``dc_dq``: ``∂(Ṡη)/∂q`` (nv, nv); ``dc_deta``: ``∂(Ṡη)/∂η`` (nv, nη).
        """
        nv, ne = self.nv, self.n_eta
        dS: dict[int, np.ndarray] = {}
        dc_dq = np.zeros((nv, nv))
        dc_deta = np.zeros((nv, ne))
        for m, cols in self._varying:
            eb = eta[cols]
            dSb = m.dS_dq(q)
            if dSb is None:
                dSb = self._fd_dS(m, q)
            dcb = m.dSdot_eta(q, eb)
            if dcb is None:
                dcb = self._fd_dc(m, q, eb)
            for j, blk in dSb.items():
                if j not in dS:
                    dS[j] = np.zeros((nv, ne))
                dS[j][np.ix_(m.v_idx, cols)] = blk
            dq_b, deta_b = dcb
            for j, col in dq_b.items():
                dc_dq[m.v_idx, j] += col
            dc_deta[np.ix_(m.v_idx, cols)] += deta_b
        return dS, dc_dq, dc_deta

    def _shift(self, q, j, h):
        dq = np.zeros(self.nv)
        dq[j] = h
        return pin.integrate(self.model, q, dq)

    def _fd_dS(self, m, q) -> dict[int, np.ndarray]:
        """Central difference of S_b along every tangent direction (non-zero ones kept)."""
        h, out = self.fd_eps, {}
        for j in range(self.nv):
            d = (m.S(self._shift(q, j, h)) - m.S(self._shift(q, j, -h))) / (2 * h)
            if np.any(d != 0.0):
                out[j] = d
        return out

    def _fd_dc(self, m, q, eb) -> tuple[dict[int, np.ndarray], np.ndarray]:
        """Central differences of c_b = Ṡ_b η_b in q (tangent) and in η_b."""
        h, out = self.fd_eps, {}
        for j in range(self.nv):
            qp, qm = self._shift(q, j, h), self._shift(q, j, -h)
            d = (m.Sdot(qp, eb) @ eb - m.Sdot(qm, eb) @ eb) / (2 * h)
            if np.any(d != 0.0):
                out[j] = d
        deta = np.zeros((len(m.v_idx), m.n_eta))
        for k in range(m.n_eta):
            ep, em = eb.copy(), eb.copy()
            ep[k] += h
            em[k] -= h
            deta[:, k] = (m.Sdot(q, ep) @ ep - m.Sdot(q, em) @ em) / (2 * h)
        return out, deta

    def dS_eta_dq(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """``∂(S(q) η)/∂q`` (nv, nv), tangent coordinates: how ``v`` moves with q at fixed η."""
        q = check_configuration(self.model, q)
        eta = check_vector(eta, self.n_eta, "eta")
        out = np.zeros((self.nv, self.nv))
        if self._varying:
            for j, dSj in self.S_derivatives(q, eta)[0].items():
                out[:, j] = dSj @ eta
        return out

    # -------------------------------------------------------------- forward dynamics
    def __call__(self, q, eta, tau) -> ForwardDerivatives:
        """``f`` and ``∂f/∂q`` (tangent), ``∂f/∂η``, ``∂f/∂τ`` at ``(q, η, τ)``."""
        dyn = self.dynamics
        q, eta = dyn._check(q, eta)
        tau = check_vector(tau, dyn.nu, "tau")
        if dyn.fast is not None:
            eta_dot = dyn.fast.eta_dot(q, eta, tau)
        else:
            eta_dot = dyn.eta_dot(q, eta, tau)
        model, red, B = self.model, self.reduction, self.B
        if self._S_const is not None:
            S = self._S_const
            v = S @ eta
            a = S @ eta_dot
            dtau_dq, dtau_dv, M = pin.computeRNEADerivatives(model, self.data, q, v, a)
            gq = S.T @ dtau_dq
            geta = (S.T @ dtau_dv) @ S
        else:
            S = red.S(q)
            dS, dc_dq, dc_deta = self.S_derivatives(q, eta)
            v = S @ eta
            a = S @ eta_dot + red.Sdot_eta(q, eta)
            dtau_dq, dtau_dv, M = pin.computeRNEADerivatives(model, self.data, q, v, a)
            r = self.data.tau - B @ tau  # the constraint force Aᵀλ: Sᵀr = 0, r ≠ 0
            Gq = dtau_dq + M @ dc_dq
            for j, dSj in dS.items():
                Gq[:, j] += dtau_dv @ (dSj @ eta) + M @ (dSj @ eta_dot)
            gq = S.T @ Gq
            for j, dSj in dS.items():
                gq[:, j] += dSj.T @ r
            geta = S.T @ (dtau_dv @ S + M @ dc_deta)
        MS = M @ S
        D = S.T @ MS
        P = S.T @ B
        nv, ne = self.nv, self.n_eta
        rhs = np.hstack([gq, geta, P])
        rhs[:, : nv + ne] *= -1.0
        try:
            factor = scipy.linalg.cho_factor(D, check_finite=False)
        except np.linalg.LinAlgError:
            raise MmdynError(
                "the reduced inertia D̄ is not positive definite: some reduced velocity moves no inertia; "
                "check the description's masses and inertias"
            ) from None
        X = scipy.linalg.cho_solve(factor, rhs, check_finite=False)
        return ForwardDerivatives(eta_dot=eta_dot, dq=X[:, :nv], deta=X[:, nv : nv + ne], dtau=X[:, nv + ne :])
