r"""The compiled twin of the reduced derivatives for a velocity map ``S = S₀ R_b(θ)``.

:class:`mmdyn.reduction.ReducedDerivatives` (its ``_constant`` and ``_rotating`` paths, the
readable numpy reference) computes, from Pinocchio's ``computeRNEADerivatives(q, S₀η_b,
S₀η̇_b)`` of the body-frame system (``η_b = R_b η``; ``η_b = η`` for a constant S₀),

.. math::
    X = -D_0^{-1}\,\bigl[S_0^T\,\partial_q\mathrm{rnea},\;
        S_0^T\,\partial_v\mathrm{rnea}\,S_0,\; -P_0\bigr]
      = \bigl[\partial f_0/\partial q,\; \partial f_0/\partial\eta_b,\; \partial f_0/\partial\tau\bigr],

then, with a world-frame base rotation, the closed-form rotation of ``_rotating`` to the
robot's ``[∂f/∂q, ∂f/∂η, ∂f/∂τ]``.

Here the products use S₀'s packed sparse columns (:mod:`.layout`, as :func:`.reduced._project`
does) and the solve reuses the Cholesky factor that the ``eta_dot`` kernel has just left in
the layout's work buffer (``L`` of :func:`.layout._solver_views`, reciprocal pivots on its
diagonal): no refactorisation, two compiled calls instead of a dozen numpy calls (each ~1 µs).
:class:`CompiledDerivatives` is the entry point; the caller decides when it applies (right
after a successful compiled ``eta_dot`` at the same state).
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
import pinocchio as pin

from ..dynamics.threads import PerThread
from ..exceptions import MmdynError
from .kernel import entry, kernel
from .layout import Head, _offsets, _solver_views
from .reduced import Compiled

__all__ = ["CompiledDerivatives"]


@kernel
def _tree_rates(
    q: np.ndarray, eta: np.ndarray, eta_dot: np.ndarray, ints: np.ndarray, fl: np.ndarray, out: np.ndarray
) -> None:
    """The body-frame system's state and the tree rates Pinocchio differentiates at, into the
    rows of ``out`` (5 × max(nv, m, 5)): ``η_b = R_b η`` (row 2), ``η̇_b = R_b (η̇ + ωKη)`` (row
    3, the body-frame system's rate f₀), ``v = S₀ η_b`` (row 0) and ``S₀ η̇_b`` (row 1); with a
    base rotation, row 4 starts with ``(cos θ, sin θ, η_x, η_y, ω)`` for :func:`_derivatives`
    (which then reads no user array).  Without one (a constant S₀) η_b = η and η̇_b = η̇."""
    o_ptr, o_rows = _offsets(ints)[4:]
    nv, m, ix, iy = ints[Head.NV], ints[Head.M], ints[Head.IX], ints[Head.IY]
    for j in range(m):
        out[2, j] = eta[j]
        out[3, j] = eta_dot[j]
    if ix >= 0:
        cs, sn = q[ints[Head.IC]], q[ints[Head.IC] + 1]
        ex, ey, w = eta[ix], eta[iy], eta[ints[Head.IT]]
        fx, fy = eta_dot[ix] + w * ey, eta_dot[iy] - w * ex  # η̇ + ωKη
        out[2, ix], out[2, iy] = cs * ex + sn * ey, -sn * ex + cs * ey
        out[3, ix], out[3, iy] = cs * fx + sn * fy, -sn * fx + cs * fy
        out[4, 0], out[4, 1], out[4, 2], out[4, 3], out[4, 4] = cs, sn, ex, ey, w
    for r in range(nv):
        out[0, r] = 0.0
        out[1, r] = 0.0
    for j in range(m):
        e, d = out[2, j], out[3, j]
        for k in range(ints[o_ptr + j], ints[o_ptr + j + 1]):
            r, val = ints[o_rows + k], fl[k]
            out[0, r] += val * e
            out[1, r] += val * d


@kernel(inline=True)
def _subtract_rows(X: np.ndarray, row: np.ndarray, xi: np.ndarray, k0: int, k1: int, n: int) -> None:
    """``xi[:n] -= Σ_{k0 ≤ k < k1} row[k] X[k, :n]`` (``row``: one of L's rows), four rows at a time."""
    k = k0
    while k + 4 <= k1:
        l0, l1, l2, l3 = row[k], row[k + 1], row[k + 2], row[k + 3]
        x0, x1, x2, x3 = X[k], X[k + 1], X[k + 2], X[k + 3]
        for c in range(n):
            xi[c] -= (l0 * x0[c] + l1 * x1[c]) + (l2 * x2[c] + l3 * x3[c])
        k += 4
    while k < k1:
        lk, xk = row[k], X[k]
        for c in range(n):
            xi[c] -= lk * xk[c]
        k += 1


@kernel
def _derivatives(
    dq: np.ndarray,
    dv: np.ndarray,
    va: np.ndarray,
    ints: np.ndarray,
    fl: np.ndarray,
    w: np.ndarray,
    X: np.ndarray,
) -> None:
    """``X = -D₀⁻¹ [S₀ᵀ dq, S₀ᵀ dv S₀, -P₀]`` (m × (nv + m + nu)) from the RNEA derivatives
    ``dq = ∂rnea/∂q``, ``dv = ∂rnea/∂v`` (nv × nv), through the Cholesky factor ``L`` of D₀
    that the last ``eta_dot`` kernel left in ``w`` (:func:`~.layout._solver_views`; reciprocal
    pivots on its diagonal).  Uses the scratch block ``T`` of ``w`` for S₀ᵀ dv; leaves D₀, h₀
    and L as they were.

    With a world-frame base rotation (``ints[IX] ≥ 0``) these are the body-frame system's
    ``[∂f₀/∂q, ∂f₀/∂η_b, ∂f₀/∂τ]``, turned into the robot's ones as
    ``ReducedDerivatives._rotating`` does (``va``: :func:`_tree_rates`' rows, f₀ in row 3, cos θ,
    sin θ, η_x, η_y, ω in row 4; the θ tangent direction is the last entry of ``ints``)."""
    _, _, L, _, T = _solver_views(ints, w)
    o_ptr, o_rows = _offsets(ints)[4:]
    m, nv, nu, nnz = ints[Head.M], ints[Head.NV], ints[Head.NU], ints[Head.NNZ]
    n = nv + m + nu
    # the right-hand side, negated: [-S₀ᵀ dq, -S₀ᵀ dv S₀, P₀] (T = S₀ᵀ dv first)
    for j in range(m):
        for c in range(nv):
            X[j, c] = 0.0
            T[j, c] = 0.0
        for k in range(ints[o_ptr + j], ints[o_ptr + j + 1]):
            r, val = ints[o_rows + k], fl[k]
            for c in range(nv):
                X[j, c] -= val * dq[r, c]
                T[j, c] += val * dv[r, c]
    for i in range(m):
        for j in range(m):
            acc = 0.0
            for k in range(ints[o_ptr + j], ints[o_ptr + j + 1]):
                acc += T[i, ints[o_rows + k]] * fl[k]
            X[i, nv + j] = -acc
        for k in range(nu):
            X[i, nv + m + k] = fl[nnz + i * nu + k]
    # D₀ X = rhs by rows: L Z = rhs, then Lᵀ X = Z (the inner loops run along contiguous rows;
    # four rows at a time, about 30 % faster than one for TIAGo's 48 × 147)
    for i in range(m):
        _subtract_rows(X, L[i], X[i], 0, i, n)
        p = L[i, i]
        xi = X[i]
        for c in range(n):
            xi[c] *= p
    for i in range(m - 1, -1, -1):
        xi = X[i]
        k = i + 1
        while k + 4 <= m:
            l0, l1, l2, l3 = L[k, i], L[k + 1, i], L[k + 2, i], L[k + 3, i]
            x0, x1, x2, x3 = X[k], X[k + 1], X[k + 2], X[k + 3]
            for c in range(n):
                xi[c] -= (l0 * x0[c] + l1 * x1[c]) + (l2 * x2[c] + l3 * x3[c])
            k += 4
        while k < m:
            lk, xk = L[k, i], X[k]
            for c in range(n):
                xi[c] -= lk * xk[c]
            k += 1
        p = L[i, i]
        for c in range(n):
            xi[c] *= p
    ix, iy, it = ints[Head.IX], ints[Head.IY], ints[Head.IT]
    if ix < 0:
        return
    jt = ints[ints.shape[0] - 1]
    cs, sn, ex, ey, om = va[4, 0], va[4, 1], va[4, 2], va[4, 3], va[4, 4]
    f0x, f0y = va[3, ix], va[3, iy]
    zx, zy = nv + ix, nv + iy  # the (η_x, η_y) columns of ∂f/∂η
    # the θ column's extra terms: ∂f₀/∂η_b R_b'η, and R_b R_b'ᵀ f₀ = (-f₀_y, f₀_x)
    rx, ry = -sn * ex + cs * ey, -cs * ex - sn * ey
    for i in range(m):
        extra = X[i, zx] * rx + X[i, zy] * ry
        if i == ix:
            extra -= f0y
        elif i == iy:
            extra += f0x
        X[i, jt] += extra
    for c in range(n):  # rows: R_bᵀ
        x, y = X[ix, c], X[iy, c]
        X[ix, c] = cs * x - sn * y
        X[iy, c] = sn * x + cs * y
    for i in range(m):  # ∂f/∂η: right factor R_b, then -ωK - (Kη) e_ωᵀ
        x, y = X[i, zx], X[i, zy]
        X[i, zx] = x * cs - y * sn
        X[i, zy] = x * sn + y * cs
    X[ix, zy] -= om
    X[iy, zx] += om
    X[ix, nv + it] -= ey
    X[iy, nv + it] += ex


class CompiledDerivatives:
    """``X = [∂f/∂q, ∂f/∂η, ∂f/∂τ]`` (n_η × (nv + n_η + nu)) of a compiled reduced model,
    right after its ``eta_dot`` at the same state.

    ``compiled``: the :class:`~.reduced.Compiled` whose ``eta_dot`` (or ``checked_eta_dot``)
    has just succeeded: its work buffer holds D₀'s Cholesky factor.  ``theta_index``: the
    tangent direction of the base heading θ, needed (and only allowed) with a world-frame base
    rotation (``compiled.rot``).  No input checks (the ``eta_dot`` call made them).

    Thread-safe: Pinocchio's ``Data`` and the tree-rate buffer are per thread, and the factor
    is read from the calling thread's ``compiled.scratch().work``, where its ``eta_dot`` left it."""

    def __init__(self, compiled: Compiled, theta_index: int | None = None) -> None:
        if (compiled.rot is None) != (theta_index is None):
            raise MmdynError(
                "CompiledDerivatives: give theta_index (the base heading's tangent direction) exactly when the "
                "compiled model has a world-frame base rotation (compiled.rot is not None)"
            )
        self.compiled = compiled
        self.model = compiled.model
        nv, m = compiled.model.nv, compiled.n_eta
        self.width = nv + m + compiled.nu
        # each thread's (Pinocchio Data, the tree-rate buffer va)
        self._per_thread: PerThread[tuple[pin.Data, np.ndarray]] = PerThread(partial(_buffers, self.model, m))
        lay = compiled.layout
        self._ints = lay.ints if theta_index is None else np.append(lay.ints, np.int64(theta_index))
        self._entry: Any = None  # _derivatives' entry point, once resolved

    def __call__(self, q: np.ndarray, eta: np.ndarray, eta_dot: np.ndarray) -> np.ndarray:
        """X at ``(q, η)`` with ``η̇ = f(q, η, τ)`` (a fresh array)."""
        lay, ints = self.compiled.layout, self._ints
        data, va = self._per_thread.value
        work = self.compiled.scratch().work  # this thread's: its eta_dot's Cholesky factor
        _tree_rates(q, eta, eta_dot, ints, lay.fl, va)
        dq, dv, _ = pin.computeRNEADerivatives(self.model, data, q, va[0], va[1])
        X = np.empty((self.compiled.n_eta, self.width))
        run = self._entry
        if run is None:  # Pinocchio's results (C-contiguous views) and our buffers: fixed types
            run = self._entry = entry(_derivatives, dq, dv, va, ints, lay.fl, work, X)
        run(dq, dv, va, ints, lay.fl, work, X)
        return X


def _buffers(model: pin.Model, m: int) -> tuple[pin.Data, np.ndarray]:
    """One thread's Pinocchio ``Data`` and tree-rate buffer of :class:`CompiledDerivatives`."""
    return model.createData(), np.zeros((5, max(model.nv, m, 5)))
