r"""The reduced dynamics' hot path: ``η̇ = D̄⁻¹(P τ - C̄η - Ḡ)`` with little Python around
Pinocchio.

Every built-in velocity map has the form ``S(q) = S₀ R_b(θ)``: a **constant** ``S₀`` (the
body-frame map) times a rotation ``R_b`` of the world-frame base columns (identity
unless an omni base uses world-frame velocities; ``η_b = R_b η``).  Then, with
``y = R_b η̇``,

.. math::
    v = S_0 \eta_b, \quad \dot S\eta = S_0 \dot R_b \eta, \quad
    D_0 = S_0^T M S_0, \quad h_0 = S_0^T\,\mathrm{rnea}(q, v, \dot S\eta),

    D_0\, y = S_0^T B\,\tau - h_0, \qquad \dot\eta = R_b^T y,

which is the same projection as :class:`~.reduced.ReducedDynamics` (``D̄ = R_bᵀ D₀ R_b``,
``C̄η + Ḡ = R_bᵀ h₀``, ``P = R_bᵀ S₀ᵀ B``), rearranged so that the rotation touches two
numbers.  Per evaluation: one ``crba``, one ``rnea`` and two compiled kernels (numba)
for the sparse projection and the Cholesky solve.  ``S₀`` is stored by columns (CSC), as
it is mostly identity blocks.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..exceptions import MmdynError

__all__ = ["FastReduced", "fast_form"]

try:  # numba is a dependency; the fallback keeps mmdyn importable without a compiler
    from numba import njit
except ImportError:  # pragma: no cover
    def njit(*args, **kwargs):
        return (lambda f: f) if not args or not callable(args[0]) else args[0]


@njit(cache=True)
def _velocities(eta, ptr, rows, vals, ix, iy, it, c, s, v, a):
    """v = S₀ R_b η and a = Ṡη = S₀ Ṙ_b η (ix < 0: no rotation)."""
    n_eta = ptr.shape[0] - 1
    v[:] = 0.0
    a[:] = 0.0
    for j in range(n_eta):
        e = eta[j]
        d = 0.0
        if j == ix:
            e = c * eta[ix] + s * eta[iy]
            d = eta[it] * (-s * eta[ix] + c * eta[iy])
        elif j == iy:
            e = -s * eta[ix] + c * eta[iy]
            d = eta[it] * (-c * eta[ix] - s * eta[iy])
        for k in range(ptr[j], ptr[j + 1]):
            v[rows[k]] += vals[k] * e
            if d != 0.0:
                a[rows[k]] += vals[k] * d


@njit(cache=True)
def _project(M, hfull, ptr, rows, vals, D, h):
    """D = S₀ᵀ M S₀ and h = S₀ᵀ hfull (S₀ in CSC)."""
    n_eta = ptr.shape[0] - 1
    for i in range(n_eta):
        acc = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            acc += vals[k] * hfull[rows[k]]
        h[i] = acc
        for j in range(i, n_eta):
            acc = 0.0
            for k in range(ptr[i], ptr[i + 1]):
                r = rows[k]
                sk = vals[k]
                for l in range(ptr[j], ptr[j + 1]):
                    acc += sk * M[r, rows[l]] * vals[l]
            D[i, j] = acc
            D[j, i] = acc


@njit(cache=True)
def _solve_reduced(M, hfull, tau, P0, ptr, rows, vals, ix, iy, c, s, D, h, L, out):
    """η̇ = R_bᵀ D₀⁻¹ (P₀ τ - h₀) into ``out``; False if D₀ is not positive definite."""
    _project(M, hfull, ptr, rows, vals, D, h)
    n = D.shape[0]
    rhs = np.empty(n)
    for i in range(n):
        acc = -h[i]
        for k in range(tau.shape[0]):
            acc += P0[i, k] * tau[k]
        rhs[i] = acc
    if not _cholesky_solve(D, rhs, L, out):
        return False
    if ix >= 0:
        yx, yy = out[ix], out[iy]
        out[ix] = c * yx - s * yy
        out[iy] = s * yx + c * yy
    return True


@njit(cache=True)
def _cholesky_solve(D, rhs, L, out):
    """Solve D out = rhs for symmetric positive definite D; False if D is not SPD."""
    n = D.shape[0]
    for j in range(n):
        acc = D[j, j]
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > 0.0:
            return False
        L[j, j] = np.sqrt(acc)
        for i in range(j + 1, n):
            acc = D[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc / L[j, j]
    for i in range(n):  # L z = rhs
        acc = rhs[i]
        for k in range(i):
            acc -= L[i, k] * out[k]
        out[i] = acc / L[i, i]
    for i in range(n - 1, -1, -1):  # Lᵀ out = z
        acc = out[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * out[k]
        out[i] = acc / L[i, i]
    return True


def fast_form(reduction):
    """``(S0, rot)`` if ``S(q) = S0 R_b(θ)`` (see the module doc), else None.

    ``rot`` is ``(ix, iy, itheta, cos_q_index)`` for world-frame omni bases, or None.
    """
    from .wheels import OmniDrive

    rot = None
    for m in reduction.maps:
        if m.constant:
            continue
        if isinstance(m, OmniDrive) and m.frame == "world" and rot is None:
            cols = reduction.eta_slice(m)
            rot = (int(cols[0]), int(cols[1]), int(cols[2]), int(m._c))
        else:
            return None
    S0 = np.zeros((reduction.nv, reduction.n_eta))
    for m, cols in zip(reduction.maps, reduction._eta_idx):
        block = m.S(None) if m.constant else np.vstack([np.eye(3), m._W])
        S0[np.ix_(m.v_idx, cols)] = block
    return S0, rot


class FastReduced:
    """Compiled evaluation of the reduced model for reductions of the form S₀ R_b(θ)."""

    def __init__(self, model: pin.Model, reduction, B: np.ndarray):
        form = fast_form(reduction)
        if form is None:
            raise MmdynError("this reduction has a velocity map that is not of the form S0·R_b(θ)")
        S0, rot = form
        self.model, self.data = model, model.createData()
        self.S0 = S0
        cols = [np.flatnonzero(S0[:, j]) for j in range(S0.shape[1])]
        self.ptr = np.concatenate([[0], np.cumsum([len(c) for c in cols])]).astype(np.int64)
        self.rows = np.concatenate(cols).astype(np.int64)
        self.vals = np.concatenate([S0[c, j] for j, c in enumerate(cols)])
        self.rot = rot
        self.P0 = np.ascontiguousarray(S0.T @ B)
        n, m = model.nv, S0.shape[1]
        self._v, self._a = np.zeros(n), np.zeros(n)
        self._D, self._h, self._L = np.zeros((m, m)), np.zeros(m), np.zeros((m, m))
        self._y = np.zeros(m)
        self.n_eta = m

    def _cs(self, q):
        if self.rot is None:
            return -1, -1, -1, 1.0, 0.0
        ix, iy, it, ic = self.rot
        return ix, iy, it, q[ic], q[ic + 1]

    def velocities(self, q, eta):
        """(v, Ṡη) as new arrays."""
        ix, iy, it, c, s = self._cs(q)
        v, a = np.empty(self.model.nv), np.empty(self.model.nv)
        _velocities(eta, self.ptr, self.rows, self.vals, ix, iy, it, c, s, v, a)
        return v, a

    def rotation(self, q) -> np.ndarray | None:
        """R_b(θ) (n_eta × n_eta), or None when there is no world-frame base column."""
        if self.rot is None:
            return None
        ix, iy, _, c, s = self._cs(q)
        Rb = np.eye(self.n_eta)
        Rb[ix, ix], Rb[ix, iy], Rb[iy, ix], Rb[iy, iy] = c, s, -s, c
        return Rb

    def terms(self, q, eta):
        """``(M, D̄, C̄η + Ḡ, P, S, v, Ṡη)`` in the robot's coordinates (no input checks)."""
        ix, iy, it, c, s = self._cs(q)
        v, a = np.empty(self.model.nv), np.empty(self.model.nv)
        _velocities(eta, self.ptr, self.rows, self.vals, ix, iy, it, c, s, v, a)
        M = pin.crba(self.model, self.data, q)
        hfull = pin.rnea(self.model, self.data, q, v, a)
        D, h = np.empty((self.n_eta, self.n_eta)), np.empty(self.n_eta)
        _project(M, hfull, self.ptr, self.rows, self.vals, D, h)
        Rb = self.rotation(q)
        if Rb is None:
            return M, D, h, self.P0.copy(), self.S0, v, a
        return M, Rb.T @ D @ Rb, Rb.T @ h, Rb.T @ self.P0, self.S0 @ Rb, v, a

    def eta_dot(self, q, eta, tau) -> np.ndarray:
        """η̇ in the robot's η coordinates (no input checks: the hot path)."""
        ix, iy, it, c, s = self._cs(q)
        v, a = self._v, self._a
        _velocities(eta, self.ptr, self.rows, self.vals, ix, iy, it, c, s, v, a)
        M = pin.crba(self.model, self.data, q)
        hfull = pin.rnea(self.model, self.data, q, v, a)
        out = np.empty(self.n_eta)
        if not _solve_reduced(M, hfull, tau, self.P0, self.ptr, self.rows, self.vals, ix, iy, c, s,
                              self._D, self._h, self._L, out):  # fmt: skip
            w = np.linalg.eigvalsh(self._D)
            raise MmdynError(
                f"the reduced inertia D̄ is not positive definite (smallest eigenvalue {w[0]:.3g}): some reduced "
                f"velocity moves no inertia; check the description's masses and inertias"
            )
        return out
