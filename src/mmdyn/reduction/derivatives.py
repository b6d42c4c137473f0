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
force ``Aᵀλ``; only ``Sᵀr`` vanishes), so the ``(∂_j S)ᵀ r`` term is kept.  It equals
``(A ∂_j S)ᵀ λ = -(∂_j A S)ᵀ λ``: zero when the constraint matrix A does not depend on q, as
for every built-in map (their A is constant in the body frame), and not zero for maps with
q-dependent constraints (``tests/test_derivatives.py`` checks one).

Conventions: ``∂f/∂q`` has ``nv`` columns, the tangent directions of Pinocchio's
configuration manifold — column ``j`` is ``d/dε f(integrate(model, q, ε e_j), η, τ)`` at
ε = 0: for the planar root ``[v_x, v_y, ω]`` in the **body frame**, for a continuous joint
its angle.  Every tree direction has a column, those of wheels and closed-loop passive
joints included (f is defined on the whole tree manifold; an admissible motion
``δq = S(q) δη`` combines them).  ``∂f/∂η`` is ``(n_η, n_η)`` in ``Reduction.names`` order,
``∂f/∂τ = D̄⁻¹ P`` is ``(n_η, n_u)`` in the actuators' order.

Three paths, the same numbers (tested to 1e-9): a constant S (differential bases, body-frame
omni bases, TIAGo) needs only Pinocchio's derivatives projected (large S by index gathers;
with the compiled dynamics, one kernel, :class:`mmdyn.fast.CompiledDerivatives`, does the
products and the solve through ``eta_dot``'s Cholesky factor — and the rotation below for
``S₀ R_b(θ)`` — tested equal to these numpy paths to 1e-12 in
``tests/test_derivatives_compiled.py``);
``S = S₀ R_b(θ)`` (a world-frame omni base, :mod:`.fast`) has closed forms for ``∂S/∂θ``,
``Ṡη`` and their derivatives (:meth:`ReducedDerivatives._rotating`); any other reduction
takes them from each velocity map's :meth:`~.maps.VelocityMap.dS_dq` and
:meth:`~.maps.VelocityMap.dSdot_eta` (analytic for every built-in map).  A map that returns
``None`` there (no analytic form) is differentiated by central finite differences on the
manifold, step :data:`FD_EPS` (truncation ~ ε², round-off ~ 1e-16/ε: about 1e-10 relative).

Passive spring–damper joints (:mod:`.passive`, ``g`` gains ``−Sᵀ f(q, v)``) are included:
``∂f/∂q = −k`` and ``∂f/∂v = −d`` are diagonal on the passive joints' own rows, where S is
constant (their identity columns), so ``∂g/∂q += Sᵀ diag(k)`` and ``∂g/∂η += Sᵀ diag(d) S``
on those rows, and the constraint force ``r`` loses ``f``.

Cost: one ``eta_dot`` (crba + rnea + the compiled projection), one
``computeRNEADerivatives``, a few products and one solve with ``nv + nη + nu`` right-hand
sides; see :mod:`mmdyn.perf.derivatives` for the measured ratio to one ``eta_dot``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

try:  # scipy is an extra (mmdyn[sim]); without it the solve below is numpy's
    from scipy.linalg import lapack
except ImportError:  # the core install
    lapack = None

from ..dynamics import check_configuration, check_vector
from ..dynamics.threads import PerThread
from ..fast import CompiledDerivatives
from .form import fast_form
from .maps import VelocityMap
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
        generic: take the derivatives of S and Ṡη from the velocity maps' own methods
            (:meth:`~.maps.VelocityMap.dS_dq`, :meth:`~.maps.VelocityMap.dSdot_eta`, or
            finite differences) even when S has the form ``S₀ R_b(θ)``, for which a closed
            form is used by default (every built-in robot).
        compiled: for ``S = S₀ R_b(θ)`` with the compiled dynamics (``dynamics.fast``), take
            the compiled twin :class:`mmdyn.fast.CompiledDerivatives` (default); False: the
            numpy paths :meth:`_constant` / :meth:`_rotating` (the readable reference, tested
            equal to 1e-12).
    """

    def __init__(
        self, dynamics: ReducedDynamics, *, fd_eps: float = FD_EPS, generic: bool = False, compiled: bool = True
    ) -> None:
        self.dynamics = dynamics
        self.model = dynamics.model
        self._data = PerThread(self.model.createData)  # each thread's Pinocchio Data
        self.reduction = dynamics.reduction
        self.B = dynamics.B
        self.fd_eps = float(fd_eps)
        red = self.reduction
        self.nv, self.n_eta, self.nu = red.nv, red.n_eta, self.B.shape[1]
        #: the maps whose S depends on q: (map, its η columns)
        self._varying = [(m, cols) for m, cols in zip(red.maps, red._eta_idx) if not m.constant]
        self._form = None if generic else fast_form(red, dynamics.passive)
        if self._form is not None:
            S0, rot = self._form
            self._S0 = S0
            self._S0T = np.ascontiguousarray(S0.T)
            self._mP0 = -(S0.T @ self.B)  # the solve negates [∂g/∂q, ∂g/∂η, -P] at once
            self._sparse = _SparseColumns(S0) if rot is None and self.nv > _DENSE_NV else None
            self._sparse_P = None if self._sparse is None else _SparseColumns(S0.T @ self.B)
            if rot is not None:
                ix, iy, it, ic = rot
                omni = next(m for m in red.maps if not m.constant)
                self._rot = (ix, iy, it, ic, int(omni.v_idx[2]))  # + the θ tangent direction
                self._xy = slice(ix, ix + 2) if iy == ix + 1 else [ix, iy]
                self._s0x, self._s0y = S0[:, ix].copy(), S0[:, iy].copy()
        #: the compiled twin of the S₀ R_b(θ) paths _constant and _rotating (None: the numpy paths below)
        self._kernel: CompiledDerivatives | None = None
        if compiled and dynamics.fast is not None and self._form is not None:
            self._kernel = CompiledDerivatives(dynamics.fast, None if self._form[1] is None else self._rot[4])

    @property
    def data(self) -> pin.Data:
        """This thread's Pinocchio ``Data`` (one per thread: the derivatives are thread-safe)."""
        return self._data.value

    # -------------------------------------------------------------- kinematic terms
    def S_derivatives(self, q: np.ndarray, eta: np.ndarray) -> tuple[dict[int, np.ndarray], np.ndarray, np.ndarray]:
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

    def _shift(self, q: np.ndarray, j: int, h: float) -> np.ndarray:
        dq = np.zeros(self.nv)
        dq[j] = h
        return pin.integrate(self.model, q, dq)

    def _fd_dS(self, m: VelocityMap, q: np.ndarray) -> dict[int, np.ndarray]:
        """Central difference of S_b along every tangent direction (non-zero ones kept)."""
        h, out = self.fd_eps, {}
        for j in range(self.nv):
            d = (m.S(self._shift(q, j, h)) - m.S(self._shift(q, j, -h))) / (2 * h)
            if np.any(d != 0.0):
                out[j] = d
        return out

    def _fd_dc(self, m: VelocityMap, q: np.ndarray, eb: np.ndarray) -> tuple[dict[int, np.ndarray], np.ndarray]:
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

    def kinematics(self, q: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, dict[int, np.ndarray]]:
        """``(S(q), {j: ∂(S η)/∂q_j})`` at ``(q, η)`` (no input checks; only the tangent
        directions S depends on).  The kinematics ``v = S(q) η`` of a simulation step."""
        if self._form is not None:
            S0, rot = self._form
            if rot is None:
                return S0, {}
            ix, iy, it, ic, jt = self._rot
            cs, sn = q[ic], q[ic + 1]
            s0x, s0y = self._s0x, self._s0y
            S = S0.copy()
            S[:, ix] = cs * s0x - sn * s0y
            S[:, iy] = sn * s0x + cs * s0y
            return S, {jt: eta[ix] * (-sn * s0x - cs * s0y) + eta[iy] * (cs * s0x - sn * s0y)}
        S = self.reduction.S(q)
        if not self._varying:
            return S, {}
        return S, {j: dSj @ eta for j, dSj in self.S_derivatives(q, eta)[0].items()}

    def dS_eta_dq(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """``∂(S(q) η)/∂q`` (nv, nv), tangent coordinates: how ``v`` moves with q at fixed η."""
        q = check_configuration(self.model, q)
        eta = check_vector(eta, self.n_eta, "eta")
        out = np.zeros((self.nv, self.nv))
        for j, col in self.kinematics(q, eta)[1].items():
            out[:, j] = col
        return out

    # -------------------------------------------------------------- forward dynamics
    def __call__(self, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> ForwardDerivatives:
        """``f`` and ``∂f/∂q`` (tangent), ``∂f/∂η``, ``∂f/∂τ`` at ``(q, η, τ)``."""
        dyn = self.dynamics
        nv, ne = self.nv, self.n_eta
        if dyn.fast is not None:  # float64 vectors, valid, finite η̇: checked in the one compiled call
            eta_dot = dyn.fast.checked_eta_dot(q, eta, tau)
            if eta_dot is None:  # the full checks convert or explain
                q, eta = dyn._check(q, eta)
                tau = check_vector(tau, dyn.nu, "tau")
                eta_dot = dyn.fast.eta_dot(q, eta, tau)
            if self._kernel is not None:  # S₀ R_b(θ): one compiled call, through eta_dot's Cholesky factor
                X = self._kernel(q, eta, eta_dot)
                return ForwardDerivatives(eta_dot=eta_dot, dq=X[:, :nv], deta=X[:, nv : nv + ne], dtau=X[:, nv + ne :])
            # the kernel has just projected D₀ = S₀ᵀ M S₀ into its work buffer (rows :nη, see
            # mmdyn.fast.layout): reuse it (for S₀ R_b(θ), D₀ is what the body-frame system needs)
            D0 = dyn.fast.scratch().work[:ne, :ne].copy()  # (this thread's)
        else:
            q, eta = dyn._check(q, eta)
            tau = check_vector(tau, dyn.nu, "tau")
            eta_dot = dyn.eta_dot(q, eta, tau)
            D0 = None
        if self._form is None:
            rhs, D = self._generic(q, eta, eta_dot, tau)
        elif self._form[1] is None:
            rhs, D = self._constant(q, eta, eta_dot, D0)
            if self._sparse is not None:  # rhs = [∂g/∂q, ∂g/∂η]; ∂f/∂τ = D̄⁻¹ P with P = S₀ᵀB sparse
                Dinv = np.linalg.inv(D)
                X = Dinv @ rhs
                X *= -1.0
                dtau = self._sparse_P.XS(Dinv)  # type: ignore[union-attr]  # set with _sparse
                return ForwardDerivatives(eta_dot=eta_dot, dq=X[:, :nv], deta=X[:, nv:], dtau=dtau)
        else:
            return self._rotating(q, eta, eta_dot, D0)
        X = _spd_solve(D, rhs)
        X *= -1.0  # ∂η̇/∂x = -D̄⁻¹ ∂g/∂x, with ∂g/∂τ = -P
        return ForwardDerivatives(eta_dot=eta_dot, dq=X[:, :nv], deta=X[:, nv : nv + ne], dtau=X[:, nv + ne :])

    # the three paths: _constant and _generic return (rhs = [∂g/∂q, ∂g/∂η, ∂g/∂τ = -P], D̄)
    # (_constant without the P block for large S), _rotating the derivatives themselves
    def _constant(
        self, q: np.ndarray, eta: np.ndarray, eta_dot: np.ndarray, D: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """S = S₀ constant: ∂g/∂q = Sᵀ ∂_q rnea, ∂g/∂η = Sᵀ ∂_v rnea S (``D``: D₀ if known)."""
        S, nv, ne = self._S0, self.nv, self.n_eta
        dtau_dq, dtau_dv, M = pin.computeRNEADerivatives(self.model, self.data, q, S @ eta, S @ eta_dot)
        sp = self._sparse
        if sp is None:  # small: few, dense products (each numpy call costs ~1 µs)
            if D is None:
                T = self._S0T @ np.hstack([dtau_dq, dtau_dv, M])
                U = T[:, nv:].reshape(ne, 2, nv) @ S
                return np.hstack([T[:, :nv], U[:, 0], self._mP0]), U[:, 1]
            T = self._S0T @ np.hstack([dtau_dq, dtau_dv])
            return np.hstack([T[:, :nv], T[:, nv:] @ S, self._mP0]), D
        else:  # large: index gathers; P is left to __call__ (D̄⁻¹P by gathers too)
            rhs = np.empty((ne, nv + ne))
            sp.StX(dtau_dq, rhs[:, :nv])
            sp.XS(sp.StX(dtau_dv), rhs[:, nv:])
            if D is None:
                D = sp.XS(sp.StX(M))
            return rhs, D

    def _rotating(
        self, q: np.ndarray, eta: np.ndarray, eta_dot: np.ndarray, D0: np.ndarray | None = None
    ) -> ForwardDerivatives:
        r"""S = S₀ R_b(θ) (world-frame omni base), through the body-frame system.

        With ``η_b = R_b η`` the system is the constant-S₀ one, ``η̇_b = f₀(q, η_b, τ)``
        (v = S₀ η_b, v̇ = S₀ η̇_b), and ``R_bᵀ Ṙ_b = ω K`` is constant (``Kη = (η_y, -η_x)`` on
        the base's world-frame columns, ω = θ̇), so

        .. math::
            f = R_b^T f_0(q, R_b\eta, \tau) - \omega K\eta, \qquad
            \partial_\tau f = R_b^T \partial_\tau f_0, \qquad
            \partial_\eta f = R_b^T \partial_{\eta_b} f_0\, R_b - \omega K - (K\eta)\, e_\omega^T,

            \partial_q f = R_b^T \partial_q f_0 \;+\; e_\theta\text{-column: }
            R_b'^T f_0 + R_b^T \partial_{\eta_b} f_0\, R_b'\eta .

        (Equal to the map-based chain rule through ∂S/∂θ and Ṡη, tested to 1e-9.)
        """
        ix, iy, it, ic, jt = self._rot
        nv, ne = self.nv, self.n_eta
        cs, sn = q[ic : ic + 2].tolist()  # Python floats: cheaper scalar arithmetic
        el, fl = eta.tolist(), eta_dot.tolist()
        ex, ey, w = el[ix], el[iy], el[it]
        eb = eta.copy()
        eb[ix], eb[iy] = cs * ex + sn * ey, -sn * ex + cs * ey
        fx, fy = fl[ix] + w * ey, fl[iy] - w * ex  # f + ωKη
        f0 = eta_dot.copy()
        f0x, f0y = cs * fx + sn * fy, -sn * fx + cs * fy
        f0[ix], f0[iy] = f0x, f0y
        rhs, D = self._constant(q, eb, f0, D0)
        X = _spd_solve(D, rhs)
        X *= -1.0  # [∂f₀/∂q, ∂f₀/∂η_b, ∂f₀/∂τ]
        xy = self._xy  # the base's (η_x, η_y) rows/columns: a slice when adjacent
        Z = X[:, nv : nv + ne]
        # the θ column's extra terms (before the rotations): ∂f₀/∂η_b R_b'η, and R_b R_b'ᵀ f₀
        # = (-f₀_y, f₀_x), which is R_b'ᵀ f₀ once the rows are rotated by R_bᵀ below
        extra = Z[:, xy] @ np.array([-sn * ex + cs * ey, -cs * ex - sn * ey])
        extra[ix] -= f0y
        extra[iy] += f0x
        X[:, jt] += extra
        Rt = np.array([[cs, -sn], [sn, cs]])  # R_bᵀ on the (x, y) block
        X[xy] = Rt @ X[xy]  # rows: R_bᵀ
        Z[:, xy] = Z[:, xy] @ Rt.T  # ∂f/∂η: right factor R_b, then -ωK - (Kη) e_ωᵀ
        Z[ix, iy] -= w
        Z[iy, ix] += w
        Z[ix, it] -= ey
        Z[iy, it] += ex
        return ForwardDerivatives(eta_dot=eta_dot, dq=X[:, :nv], deta=Z, dtau=X[:, nv + ne :])

    def _generic(
        self, q: np.ndarray, eta: np.ndarray, eta_dot: np.ndarray, tau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Any reduction: S, Ṡη and their derivatives from the velocity maps."""
        red, B, nv, ne = self.reduction, self.B, self.nv, self.n_eta
        S = red.S(q)
        v = S @ eta
        a = S @ eta_dot + red.Sdot_eta(q, eta)
        dtau_dq, dtau_dv, M = pin.computeRNEADerivatives(self.model, self.data, q, v, a)
        rhs = np.empty((ne, nv + ne + self.nu))
        if self._varying:
            dS, dc_dq, dc_deta = self.S_derivatives(q, eta)
            r = self.data.tau - B @ tau  # the constraint force Aᵀλ: Sᵀr = 0, r ≠ 0
            if self.dynamics.passive is not None:
                r = r - self.dynamics.passive.force(q, v)
            Gq = dtau_dq + M @ dc_dq
            pfv = self.dynamics.passive
            for j, dSj in dS.items():
                Gq[:, j] += dtau_dv @ (dSj @ eta) + M @ (dSj @ eta_dot)
                if pfv is not None:  # a damper on a joint whose S rows vary: −∂f/∂v · ∂v/∂q
                    Gq[pfv.vi, j] += pfv.damping(v) * (dSj @ eta)[pfv.vi]
            gq = S.T @ Gq
            for j, dSj in dS.items():
                gq[:, j] += dSj.T @ r
            rhs[:, :nv] = gq
            rhs[:, nv : nv + ne] = S.T @ (dtau_dv @ S + M @ dc_deta)
        else:
            rhs[:, :nv] = S.T @ dtau_dq
            rhs[:, nv : nv + ne] = S.T @ dtau_dv @ S
        rhs[:, nv + ne :] = -(S.T @ B)
        pf = self.dynamics.passive
        if pf is not None:  # g −= Sᵀ f: ∂f/∂q = −k, ∂f/∂v = −d (diagonal; S's rows there are constant)
            Si = S[pf.vi]
            rhs[:, pf.vi] += Si.T * pf.k
            rhs[:, nv : nv + ne] += (Si.T * pf.damping(v)) @ Si
        return rhs, S.T @ (M @ S)


#: Above this many tree velocities a constant S is applied by index gathers (:class:`_SparseColumns`).
_DENSE_NV = 24


class _SparseColumns:
    """Products with a constant matrix S whose columns mostly have one non-zero entry.

    ``Sᵀ X`` and ``X S`` gather (and scale) the rows/columns of those columns and multiply
    only the others (base, wheels, couplings): for TIAGo's S (51 × 48, 46 unit columns) and
    P = SᵀB (48 × 48, its transmissions' gains) this replaces dense products by index copies.
    """

    def __init__(self, S: np.ndarray) -> None:
        single = [j for j in range(S.shape[1]) if np.count_nonzero(S[:, j]) == 1]
        self.unit_cols = np.array(single, dtype=int)
        self.unit_rows = np.array([int(np.flatnonzero(S[:, j])[0]) for j in single], dtype=int)
        vals = S[self.unit_rows, self.unit_cols]
        self.scale = None if np.all(vals == 1.0) else vals  # None: plain copies
        self.rest_cols = np.array([j for j in range(S.shape[1]) if j not in single], dtype=int)
        self.S_rest = np.ascontiguousarray(S[:, self.rest_cols])
        self.n = S.shape[1]

    def StX(self, X: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Sᵀ X (into ``out`` if given)."""
        if out is None:
            out = np.empty((self.n, X.shape[1]))
        if self.scale is None:
            out[self.unit_cols] = X[self.unit_rows]
        else:
            out[self.unit_cols] = X[self.unit_rows] * self.scale[:, None]
        if self.rest_cols.size:
            out[self.rest_cols] = self.S_rest.T @ X
        return out

    def XS(self, X: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """X S (into ``out`` if given)."""
        if out is None:
            out = np.empty((X.shape[0], self.n))
        if self.scale is None:
            out[:, self.unit_cols] = X[:, self.unit_rows]
        else:
            out[:, self.unit_cols] = X[:, self.unit_rows] * self.scale
        if self.rest_cols.size:
            out[:, self.rest_cols] = X @ self.S_rest
        return out


#: Up to this size D̄ X = rhs is solved by LAPACK's Cholesky (dposv, ~2 µs); beyond it by an
#: explicit inverse and one matrix product (numpy), which on a loaded multi-core machine stays
#: far faster than the triangular solves (their BLAS threads stall).
_SMALL = 16


def _spd_solve(D: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """D⁻¹ rhs for the symmetric positive definite D̄ (eta_dot has just factorised it, or raised)."""
    if D.shape[0] <= _SMALL and lapack is not None:
        _, x, info = lapack.dposv(D, rhs, lower=1)
        if info == 0:
            return x
    return np.linalg.inv(D) @ rhs
