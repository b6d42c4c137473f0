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
``C̄η + Ḡ = R_bᵀ h₀``, ``P = R_bᵀ P₀`` with ``P₀ = S₀ᵀ B``), rearranged so that the
rotation touches two numbers.  Computed torque inverts it:
``τ = P₀⁻¹ (D₀ R_b a + h₀)`` gives ``η̇ = a``.

Per evaluation: one ``crba``, one ``rnea`` and a compiled kernel (numba).  A call into a
compiled function costs about 50 ns per array argument, so the kernels take a **packed
layout**: one int64 array ``ints`` (sizes, the rotation's indices, the tree-coordinate
indices of :class:`~mmdyn.simulation.TreeCoordinates`, ``S₀`` in compressed columns) and
one float64 array ``fl`` (``S₀``'s values, ``P₀``, ``P₀⁻¹``); see :class:`Layout`.  Inside a
kernel, a view (slice) costs ~10 ns of reference counting unless the compiler inlines it,
and a reshape more: the kernels index ``ints`` at offsets (:func:`_offsets`), take their
matrices as blocks of rows of one 2-D work buffer (:func:`_work_views`) and make their
views once, at the top, in inlined helpers.  ``tests/test_perf.py`` checks every path
against the straightforward numpy one.

The last evaluation is memoised: a computed-torque controller and the first RK4 stage at
the same ``(q, η)`` share one ``crba`` and one ``rnea``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..exceptions import MmdynError
from ..kernel_cache import ensure_fresh

__all__ = ["HAVE_NUMBA", "FastReduced", "Layout", "fast_form", "kernel"]

try:  # numba is an extra (mmdyn[fast]); without it ReducedDynamics takes its numpy path
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # the core install: the kernels stay plain (uncalled) Python functions
    HAVE_NUMBA = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        return (lambda f: f) if not args or not callable(args[0]) else args[0]


def kernel(fn=None, *, inline: bool = False):
    """Compile ``fn`` as one of mmdyn's kernels: cached next to the package (a fresh install
    compiles on first use), and numpy's error model (no Python-style zero-division checks:
    a zero pivot is tested explicitly where it matters, the rest propagates inf/NaN, which the
    divergence checks catch).  ``inline=True`` (``@kernel(inline=True)``): inlined into its
    callers at compile time — for the small helpers that make views, whose results would
    otherwise cost reference counting at every call.  Every module that uses it must be
    listed in :data:`mmdyn.kernel_cache.KERNEL_MODULES` (a test checks)."""
    if fn is None:
        return lambda f: kernel(f, inline=inline)
    ensure_fresh()  # numba's cache does not notice a changed kernel in another module
    return njit(cache=True, error_model="numpy", inline="always" if inline else "never")(fn)


# header of the packed int layout
_NX, _NQ, _NV, _M, _NU, _IX, _IY, _IT, _IC, _N1, _N2, _NNZ, _HEAD = range(13)


@kernel(inline=True)
def _offsets(ints):
    """Where the packed int layout's arrays start: (iq1, jx1, iq2, jx2, ptr, rows).

    The kernels index ``ints`` at these offsets directly: a view (slice) costs ~10 ns in a
    compiled function (reference counting), more than the loops it would serve here.
    """
    n1, n2, m = ints[_N1], ints[_N2], ints[_M]
    o_iq1 = _HEAD
    o_jx1 = o_iq1 + n1
    o_iq2 = o_jx1 + n1
    o_jx2 = o_iq2 + n2
    o_ptr = o_jx2 + n2
    o_rows = o_ptr + m + 1
    return o_iq1, o_jx1, o_iq2, o_jx2, o_ptr, o_rows


@kernel
def _velocities(eta, q, ints, fl, v, a):
    """v = S₀ R_b η and a = Ṡη = S₀ Ṙ_b η."""
    o_ptr, o_rows = _offsets(ints)[4:]
    ix, iy, it = ints[_IX], ints[_IY], ints[_IT]
    cb, sb = 1.0, 0.0
    if ix >= 0:
        cb, sb = q[ints[_IC]], q[ints[_IC] + 1]
    for r in range(v.shape[0]):
        v[r] = 0.0
        a[r] = 0.0
    for j in range(ints[_M]):
        e = eta[j]
        d = 0.0
        if j == ix:
            e = cb * eta[ix] + sb * eta[iy]
            d = eta[it] * (-sb * eta[ix] + cb * eta[iy])
        elif j == iy:
            e = -sb * eta[ix] + cb * eta[iy]
            d = eta[it] * (-cb * eta[ix] - sb * eta[iy])
        for k in range(ints[o_ptr + j], ints[o_ptr + j + 1]):
            r = ints[o_rows + k]
            v[r] += fl[k] * e
            if d != 0.0:
                a[r] += fl[k] * d


@kernel
def _project(M, hfull, ints, fl, D, h, T):
    """D₀ = S₀ᵀ M S₀ into ``D`` and h₀ = S₀ᵀ hfull into ``h``.

    Through ``T = S₀ᵀ M`` (m × nv scratch; rows of the symmetric M, so the inner loops run
    over contiguous memory), then ``D₀ = T S₀`` (upper triangle, mirrored).
    """
    o_ptr, o_rows = _offsets(ints)[4:]
    m, nv = ints[_M], ints[_NV]
    for j in range(m):
        for c in range(nv):
            T[j, c] = 0.0
        hj = 0.0
        for k in range(ints[o_ptr + j], ints[o_ptr + j + 1]):
            r, val = ints[o_rows + k], fl[k]
            hj += val * hfull[r]
            for c in range(nv):
                T[j, c] += val * M[r, c]
        h[j] = hj
    for i in range(m):
        for j in range(i, m):
            acc = 0.0
            for k in range(ints[o_ptr + j], ints[o_ptr + j + 1]):
                acc += T[i, ints[o_rows + k]] * fl[k]
            D[i, j] = acc
            D[j, i] = acc


@kernel
def _cholesky_solve(D, rhs, L, out):
    """Solve D out = rhs for symmetric positive definite D; False if D is not SPD.

    ``L`` holds the factor below its diagonal and the pivots' reciprocals 1/L_jj on it
    (multiplications instead of divisions on the critical path).
    """
    n = D.shape[0]
    for j in range(n):
        acc = D[j, j]
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > 0.0:
            return False
        inv = 1.0 / np.sqrt(acc)
        L[j, j] = inv
        for i in range(j + 1, n):
            acc = D[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc * inv
    for i in range(n):  # L z = rhs
        acc = rhs[i]
        for k in range(i):
            acc -= L[i, k] * out[k]
        out[i] = acc * L[i, i]
    for i in range(n - 1, -1, -1):  # Lᵀ out = z
        acc = out[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * out[k]
        out[i] = acc * L[i, i]
    return True


def work_shape(m: int, nv: int) -> tuple[int, int]:
    """Shape of the solver's float work buffer (see :func:`_work_views`)."""
    return 3 * m + 2, max(m, nv)


@kernel(inline=True)
def _work_views(ints, w):
    """(D, h, L, rhs, T) views of the solver's work buffer ``w`` (2-D, :func:`work_shape`):
    D₀ and h₀ of the last projection, the Cholesky factor, a right-hand side and the m × nv
    scratch T = S₀ᵀ M.  Blocks of whole rows (m × the buffer's width, of which the first m,
    or nv for T, are used): views without a reshape, and C-contiguous for the compiler."""
    m = ints[_M]
    return w[:m], w[3 * m, :m], w[m : 2 * m], w[3 * m + 1, :m], w[2 * m : 3 * m]


@kernel
def _solve_projected(tau, q, ints, fl, D, h, L, rhs, out):
    """η̇ = R_bᵀ D₀⁻¹ (P₀ τ - h₀) into ``out``, from a projection (:func:`_project`);
    False if D₀ is not positive definite."""
    m, nu, nnz = ints[_M], ints[_NU], ints[_NNZ]
    for i in range(m):
        acc = -h[i]
        for k in range(nu):
            acc += fl[nnz + i * nu + k] * tau[k]
        rhs[i] = acc
    if not _cholesky_solve(D, rhs, L, out):
        return False
    ix, iy = ints[_IX], ints[_IY]
    if ix >= 0:
        c, s = q[ints[_IC]], q[ints[_IC] + 1]
        yx, yy = out[ix], out[iy]
        out[ix] = c * yx - s * yy
        out[iy] = s * yx + c * yy
    return True


@kernel
def _eta_dot(M, hfull, tau, q, ints, fl, w, out):
    """η̇ = R_bᵀ D₀⁻¹ (P₀ τ - h₀) into ``out``; False if D₀ is not positive definite."""
    D, h, L, rhs, T = _work_views(ints, w)
    _project(M, hfull, ints, fl, D, h, T)
    return _solve_projected(tau, q, ints, fl, D, h, L, rhs, out)


@kernel
def _torque_projected(acc, q, ints, fl, D, h, L, rhs, tau):
    """τ = P₀⁻¹ (D₀ R_b a + h₀) from a projection (needs a square, invertible P₀: ``fl``
    holds P₀⁻¹).  Uses ``L`` and ``rhs`` as scratch; leaves D₀, h₀ as they were."""
    m, nu, nnz = ints[_M], ints[_NU], ints[_NNZ]
    ix, iy = ints[_IX], ints[_IY]
    ab = rhs  # R_b a
    for i in range(m):
        ab[i] = acc[i]
    if ix >= 0:
        c, s = q[ints[_IC]], q[ints[_IC] + 1]
        ab[ix] = c * acc[ix] + s * acc[iy]
        ab[iy] = -s * acc[ix] + c * acc[iy]
    r = L[0]  # D₀ R_b a + h₀ (L is free until the next Cholesky)
    for i in range(m):
        total = h[i]
        for j in range(m):
            total += D[i, j] * ab[j]
        r[i] = total
    off = nnz + m * nu
    for k in range(nu):
        total = 0.0
        for i in range(m):
            total += fl[off + k * m + i] * r[i]
        tau[k] = total


@kernel
def _computed_torque(M, hfull, acc, q, ints, fl, w, tau):
    """τ = P₀⁻¹ (D₀ R_b a + h₀) (needs a square, invertible P₀: ``fl`` holds P₀⁻¹)."""
    D, h, L, rhs, T = _work_views(ints, w)
    _project(M, hfull, ints, fl, D, h, T)
    _torque_projected(acc, q, ints, fl, D, h, L, rhs, tau)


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


class Layout:
    """The packed arrays the kernels read (see the module docstring).

    ``tree`` (optional): the 1-DOF joints' configuration indices as
    ``(iq1, jx1, iq2, jx2)`` — bounded joints (one q entry) and continuous ones (cos, sin)
    with their tree-coordinate indices — for the simulation prelude.
    """

    def __init__(self, model: pin.Model, S0: np.ndarray, rot, B: np.ndarray, tree=None):
        m = S0.shape[1]
        nu = B.shape[1]
        cols = [np.flatnonzero(S0[:, j]) for j in range(m)]
        ptr = np.concatenate([[0], np.cumsum([len(c) for c in cols])]).astype(np.int64)
        rows = np.concatenate(cols).astype(np.int64)
        vals = np.concatenate([S0[c, j] for j, c in enumerate(cols)])
        iq1, jx1, iq2, jx2 = tree if tree is not None else (np.zeros(0, int),) * 4
        ix, iy, it, ic = rot if rot is not None else (-1, -1, -1, 0)
        head = [model.nv, model.nq, model.nv, m, nu, ix, iy, it, ic, len(iq1), len(iq2), len(rows)]
        self.ints = np.concatenate([head, iq1, jx1, iq2, jx2, ptr, rows]).astype(np.int64)
        P0 = np.ascontiguousarray(S0.T @ B)
        self.square = P0.shape[0] == P0.shape[1] and np.linalg.matrix_rank(P0) == m
        P0inv = np.linalg.inv(P0) if self.square else np.zeros((nu, m))
        self.fl = np.concatenate([vals, P0.ravel(), P0inv.ravel()])
        self.P0 = P0
        self.work = np.zeros(work_shape(m, model.nv))


class FastReduced:
    """Compiled evaluation of the reduced model for reductions of the form S₀ R_b(θ)."""

    def __init__(self, model: pin.Model, reduction, B: np.ndarray):
        form = fast_form(reduction)
        if form is None:
            raise MmdynError("this reduction has a velocity map that is not of the form S0·R_b(θ)")
        self.S0, self.rot = form
        self.model, self.data = model, model.createData()
        self.B = np.asarray(B, dtype=float)
        self.layout = Layout(model, self.S0, self.rot, self.B)
        self.P0 = self.layout.P0
        self.n_eta = self.S0.shape[1]
        self._v, self._a = np.zeros(model.nv), np.zeros(model.nv)
        self._key: tuple[bytes, bytes] | None = None  # (q bytes, η bytes) of the memoised evaluation
        self._M = self._hfull = None
        self.square = self.layout.square
        self._tau = np.zeros(self.B.shape[1])

    # -------------------------------------------------------------- evaluation
    def evaluate(self, q, eta):
        """``(M, rnea(q, v, Ṡη), v, Ṡη)`` at ``(q, η)``, memoised for the last state."""
        key = (q.tobytes(), eta.tobytes())
        if key == self._key:
            return self._M, self._hfull, self._v, self._a
        v, a = self._v, self._a  # reused: the memo below always describes their content
        _velocities(eta, q, self.layout.ints, self.layout.fl, v, a)
        self._M = pin.crba(self.model, self.data, q)
        self._hfull = pin.rnea(self.model, self.data, q, v, a)
        self._key = key
        return self._M, self._hfull, v, a

    def remember(self, q, eta, M, hfull, v, a) -> None:
        """Memoise an evaluation made elsewhere (the simulation's first RK4 stage)."""
        self._key = (q.tobytes(), eta.tobytes())
        self._M, self._hfull, self._v, self._a = M, hfull, v, a

    def rotation(self, q) -> np.ndarray | None:
        """R_b(θ) (n_eta × n_eta), or None when there is no world-frame base column."""
        if self.rot is None:
            return None
        ix, iy, _, ic = self.rot
        c, s = q[ic], q[ic + 1]
        Rb = np.eye(self.n_eta)
        Rb[ix, ix], Rb[ix, iy], Rb[iy, ix], Rb[iy, iy] = c, s, -s, c
        return Rb

    def terms(self, q, eta):
        """``(M, D̄, C̄η + Ḡ, P, S, v, Ṡη)`` in the robot's coordinates (no input checks)."""
        M, hfull, v, a = self.evaluate(q, eta)
        v, a = v.copy(), a.copy()
        D, h, _, _, T = _work_views(self.layout.ints, np.empty_like(self.layout.work))
        _project(M, hfull, self.layout.ints, self.layout.fl, D, h, T)
        D = D[:, : self.n_eta].copy()
        Rb = self.rotation(q)
        if Rb is None:
            return M, D, h, self.P0.copy(), self.S0, v, a
        return M, Rb.T @ D @ Rb, Rb.T @ h, Rb.T @ self.P0, self.S0 @ Rb, v, a

    def velocities(self, q, eta):
        """(v, Ṡη) as new arrays."""
        v, a = np.empty(self.model.nv), np.empty(self.model.nv)
        _velocities(eta, q, self.layout.ints, self.layout.fl, v, a)
        return v, a

    def eta_dot(self, q, eta, tau) -> np.ndarray:
        """η̇ in the robot's η coordinates (no input checks: the hot path)."""
        M, hfull, _, _ = self.evaluate(q, eta)
        out = np.empty(self.n_eta)
        self.solve(M, hfull, tau, q, out)
        return out

    def solve(self, M, hfull, tau, q, out) -> None:
        """η̇ from an evaluation, into ``out``."""
        lay = self.layout
        if not _eta_dot(M, hfull, tau, q, lay.ints, lay.fl, lay.work, out):
            m = self.n_eta
            w = np.linalg.eigvalsh(lay.work[:m, :m])
            raise MmdynError(
                f"the reduced inertia D̄ is not positive definite (smallest eigenvalue {w[0]:.3g}): some reduced "
                f"velocity moves no inertia; check the description's masses and inertias"
            )

    def computed_torque(self, q, eta, acc) -> np.ndarray | None:
        """τ with P τ = D̄ a + C̄η + Ḡ (square, invertible P); None if P is not square."""
        if not self.square:
            return None
        M, hfull, _, _ = self.evaluate(q, eta)
        lay = self.layout
        tau = np.empty(self._tau.shape[0])
        _computed_torque(M, hfull, acc, q, lay.ints, lay.fl, lay.work, tau)
        return tau
