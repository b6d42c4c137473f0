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

which is the same projection as :class:`mmdyn.reduction.ReducedDynamics` (``D̄ = R_bᵀ D₀ R_b``,
``C̄η + Ḡ = R_bᵀ h₀``, ``P = R_bᵀ P₀`` with ``P₀ = S₀ᵀ B``), rearranged so that the
rotation touches two numbers.  Computed torque inverts it:
``τ = P₀⁻¹ (D₀ R_b a + h₀)`` gives ``η̇ = a``.

Per evaluation: one ``crba``, one ``rnea`` and a compiled kernel (numba), on the packed
layout of :mod:`.layout`.  ``tests/test_perf.py`` checks every path against the
straightforward numpy one.

:func:`compile` is the one place that decides whether a reduced model runs compiled: it
returns a :class:`Compiled` or None (no numba, or a velocity map not of the form S₀ R_b(θ)).

The last evaluation is memoised: a computed-torque controller and the first RK4 stage at
the same ``(q, η)`` share one ``crba`` and one ``rnea``.  The memo, Pinocchio's ``Data`` and
the work buffers are per thread (:class:`_Scratch`, :class:`mmdyn.dynamics.threads.PerThread`):
one compiled model serves many threads, each with its own last evaluation.
"""

from __future__ import annotations

import copy
from functools import partial
from typing import Any

import numpy as np
import pinocchio as pin

from ..dynamics.threads import PerThread, Shared
from ..exceptions import MmdynError
from .kernel import HAVE_NUMBA, entry, kernel
from .layout import Head, Layout, _offsets, _solver_views, tree_indices

__all__ = ["Compiled", "compile"]


@kernel(inline=True)
def _velocities(eta: np.ndarray, q: np.ndarray, ints: np.ndarray, fl: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
    """v = S₀ R_b η and a = Ṡη = S₀ Ṙ_b η (inlined into its callers, as :func:`_project` is)."""
    o_ptr, o_rows = _offsets(ints)[4:]
    ix, iy, it = ints[Head.IX], ints[Head.IY], ints[Head.IT]
    cb, sb = 1.0, 0.0
    if ix >= 0:
        cb, sb = q[ints[Head.IC]], q[ints[Head.IC] + 1]
    for r in range(v.shape[0]):
        v[r] = 0.0
        a[r] = 0.0
    for j in range(ints[Head.M]):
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


@kernel(inline=True)
def _project(
    M: np.ndarray, hfull: np.ndarray, ints: np.ndarray, fl: np.ndarray, D: np.ndarray, h: np.ndarray, T: np.ndarray
) -> None:
    """D₀ = S₀ᵀ M S₀ into ``D`` and h₀ = S₀ᵀ hfull into ``h``.

    Through ``T = S₀ᵀ M`` (m × nv scratch; rows of the symmetric M, so the inner loops run
    over contiguous memory), then ``D₀ = T S₀`` (upper triangle, mirrored).

    Inlined into every kernel that calls it (numba IR, so each caller compiles its own copy):
    called through a symbol from another cached kernel, its speed depended on the order the
    kernels were loaded in — TIAGo's ``robot.reduced`` check ran it at 8.5 µs against 6.6 µs
    when the ``eta_dot`` kernels had loaded first.  Inlining changes no arithmetic (the
    reproduced and validated numbers are bit-identical).
    """
    o_ptr, o_rows = _offsets(ints)[4:]
    m, nv = ints[Head.M], ints[Head.NV]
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
def _cholesky_solve(D: np.ndarray, rhs: np.ndarray, L: np.ndarray, out: np.ndarray) -> bool:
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


@kernel
def _solve_projected(
    tau: np.ndarray,
    q: np.ndarray,
    ints: np.ndarray,
    fl: np.ndarray,
    D: np.ndarray,
    h: np.ndarray,
    L: np.ndarray,
    rhs: np.ndarray,
    out: np.ndarray,
) -> bool:
    """η̇ = R_bᵀ D₀⁻¹ (P₀ τ - h₀) into ``out``, from a projection (:func:`_project`);
    False if D₀ is not positive definite."""
    m, nu, nnz = ints[Head.M], ints[Head.NU], ints[Head.NNZ]
    for i in range(m):
        acc = -h[i]
        for k in range(nu):
            acc += fl[nnz + i * nu + k] * tau[k]
        rhs[i] = acc
    if not _cholesky_solve(D, rhs, L, out):
        return False
    ix, iy = ints[Head.IX], ints[Head.IY]
    if ix >= 0:
        c, s = q[ints[Head.IC]], q[ints[Head.IC] + 1]
        yx, yy = out[ix], out[iy]
        out[ix] = c * yx - s * yy
        out[iy] = s * yx + c * yy
    return True


@kernel(inline=True)
def _eta_dot(
    M: np.ndarray,
    hfull: np.ndarray,
    tau: np.ndarray,
    q: np.ndarray,
    ints: np.ndarray,
    fl: np.ndarray,
    w: np.ndarray,
    out: np.ndarray,
) -> bool:
    """η̇ = R_bᵀ D₀⁻¹ (P₀ τ - h₀) into ``out``; False if D₀ is not positive definite.
    Inlined into its callers (:func:`_solve`), as :func:`_project` is."""
    D, h, L, rhs, T = _solver_views(ints, w)
    _project(M, hfull, ints, fl, D, h, T)
    return _solve_projected(tau, q, ints, fl, D, h, L, rhs, out)


@kernel
def _torque_projected(
    acc: np.ndarray,
    q: np.ndarray,
    ints: np.ndarray,
    fl: np.ndarray,
    D: np.ndarray,
    h: np.ndarray,
    L: np.ndarray,
    rhs: np.ndarray,
    tau: np.ndarray,
) -> None:
    """τ = P₀⁻¹ (D₀ R_b a + h₀) from a projection (needs a square, invertible P₀: ``fl``
    holds P₀⁻¹).  Uses ``L`` and ``rhs`` as scratch; leaves D₀, h₀ as they were."""
    m, nu, nnz = ints[Head.M], ints[Head.NU], ints[Head.NNZ]
    ix, iy = ints[Head.IX], ints[Head.IY]
    ab = rhs  # R_b a
    for i in range(m):
        ab[i] = acc[i]
    if ix >= 0:
        c, s = q[ints[Head.IC]], q[ints[Head.IC] + 1]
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
def _computed_torque(
    M: np.ndarray,
    hfull: np.ndarray,
    acc: np.ndarray,
    q: np.ndarray,
    ints: np.ndarray,
    fl: np.ndarray,
    w: np.ndarray,
    tau: np.ndarray,
) -> None:
    """τ = P₀⁻¹ (D₀ R_b a + h₀) (needs a square, invertible P₀: ``fl`` holds P₀⁻¹)."""
    D, h, L, rhs, T = _solver_views(ints, w)
    _project(M, hfull, ints, fl, D, h, T)
    _torque_projected(acc, q, ints, fl, D, h, L, rhs, tau)


#: The tolerance on a cos/sin pair's norm (as :func:`mmdyn.dynamics.check_configuration`).
UNIT_TOL = 1e-9


@kernel(inline=True)
def _inputs_ok(q: np.ndarray, eta: np.ndarray, sizes: np.ndarray) -> bool:
    """Whether ``q`` and ``η`` are contiguous vectors of the sizes ``sizes[:2]``, finite, and
    every cos/sin pair of ``q`` (at ``sizes[3:]``) has unit norm within :data:`UNIT_TOL`
    (``|‖(c, s)‖ - 1| < tol``, Pinocchio's ``isNormalized``).  Shapes are checked here, not
    in Python, where they cost more than this whole call."""
    if q.ndim != 1 or eta.ndim != 1:
        return False
    if q.shape[0] != sizes[0] or eta.shape[0] != sizes[1]:
        return False
    if (q.shape[0] > 1 and q.strides[0] != 8) or (eta.shape[0] > 1 and eta.strides[0] != 8):
        return False  # (an array of ≤ 1 entry is contiguous)
    for i in range(q.shape[0]):
        if not np.isfinite(q[i]):
            return False
    for i in range(eta.shape[0]):
        if not np.isfinite(eta[i]):
            return False
    for k in range(3, sizes.shape[0]):
        c, s = q[sizes[k]], q[sizes[k] + 1]
        if not abs(np.sqrt(c * c + s * s) - 1.0) < UNIT_TOL:
            return False
    return True


@kernel(inline=True)
def _sizes(ints: np.ndarray) -> np.ndarray:
    """The sizes ``[nq, n_η, nu, cos/sin pair indices]`` appended to ``ints`` after the layout
    (:attr:`Compiled._ints`)."""
    return ints[_offsets(ints)[5] + ints[Head.NNZ] :]


@kernel
def _velocities_into(
    eta: np.ndarray, q: np.ndarray, ints: np.ndarray, fl: np.ndarray, v: np.ndarray, a: np.ndarray, check: bool
) -> int:
    """:func:`_velocities`, first checking the state if ``check`` — the input checks of the
    public ``reduced``/``eta_dot`` (:func:`_inputs_ok` with :func:`_sizes`), in the one call a
    new evaluation makes anyway: 0, or 1 (refused; ``v`` and ``a`` are left as they were).
    One kernel for the checked and the unchecked evaluation: the same machine code, so the
    two differ only by the checks (separately compiled copies of one loop run up to a few
    tenths of a µs apart, by where they land in memory)."""
    if check and not _inputs_ok(q, eta, _sizes(ints)):
        return 1
    _velocities(eta, q, ints, fl, v, a)
    return 0


@kernel
def _solve(
    M: np.ndarray,
    hfull: np.ndarray,
    tau: np.ndarray,
    q: np.ndarray,
    ints: np.ndarray,
    fl: np.ndarray,
    w: np.ndarray,
    out: np.ndarray,
    check: bool,
) -> int:
    """:func:`_eta_dot` into ``out``, with τ's and ``out``'s sizes tested first (:func:`_sizes`)
    and, if ``check``, the rest of ``robot.eta_dot``'s boundary checks — for a state that passed
    them when it was evaluated (:func:`_velocities_into`; ``q`` is that state's, as the caller's
    memo test ensures): a finite η̇, which a non-finite τ never gives (P₀τ is a dense product
    and NaN·0 = inf·0 = NaN; the caller's full checks then name τ).  0, 1 (a size is refused:
    ``out`` is to be ignored) or 2 (D₀ not positive definite, or — checked — a non-finite η̇).
    Vectors are read by their strides (the entry points' ``'A'`` layout).  One kernel for the
    checked and the unchecked solve, as :func:`_velocities_into`."""
    sizes = _sizes(ints)
    if tau.shape[0] != sizes[2] or out.shape[0] != sizes[1]:
        return 1
    if not _eta_dot(M, hfull, tau, q, ints, fl, w, out):
        return 2
    if check:
        for i in range(out.shape[0]):
            if not np.isfinite(out[i]):
                return 2
    return 0


#: The bound below which every entry of h₀ = S₀ᵀ rnea(…) and of the gravity torques must lie
#: for :func:`_project_into` to vouch for C̄η = R_bᵀh₀ - (S₀R_b)ᵀg being finite without
#: computing it: then |C̄η| ≤ 2·SAFE + 2·Σ|S₀|·SAFE/(2·Σ|S₀| + 1) < 3·SAFE, far below 1.8e308.
SAFE = 1e300


@kernel
def _project_into(
    M: np.ndarray, hfull: np.ndarray, g: np.ndarray, ints: np.ndarray, fl: np.ndarray, w: np.ndarray
) -> int:
    """:func:`_project` into the views :func:`~.layout._solver_views` makes of ``w``, and
    whether C̄η = R_bᵀh₀ - (S₀R_b)ᵀg is then surely finite: 0 when every |h₀| is below
    :data:`SAFE` and the gravity torques ``g`` below SAFE/(2·Σ|S₀| + 1), which
    :func:`_gravity_bound` appends to ``fl`` (:attr:`Compiled._checked_fl`), else 2 (the
    caller computes C̄η and looks).  The one projection kernel of :meth:`Compiled.terms`,
    :meth:`~Compiled.reduced_terms` and the public ``reduced``'s check (which alone reads the
    answer): one machine code for all (separately compiled copies of the projection ran up to
    0.4 µs apart on TIAGo, by where they landed in memory), its comparisons (≈ 0.03 µs on
    TIAGo, timed alone) after the projection's arithmetic (:func:`_project`'s, inlined)."""
    D, h, _, _, T = _solver_views(ints, w)
    _project(M, hfull, ints, fl, D, h, T)
    bad = 0  # counted without a branch (NaN counts: its comparisons are False): 0.03 µs, not 0.06–0.11
    for j in range(h.shape[0]):
        bad += not abs(h[j]) < SAFE
    gmax = fl[fl.shape[0] - 1]
    for r in range(g.shape[0]):
        bad += not abs(g[r]) < gmax
    return 0 if bad == 0 else 2


def _gravity_bound(fl: np.ndarray, nnz: int) -> float:
    """SAFE/(2·Σ|S₀| + 1), the bound on the gravity torques of :func:`_project_into` (``fl[:nnz]``
    holds S₀'s nonzero entries)."""
    s1 = 1.0
    for k in range(nnz):
        s1 += 2.0 * abs(float(fl[k]))
    return SAFE / s1


def _unit_pairs(model: pin.Model) -> np.ndarray | None:
    """The q indices of the cos/sin pairs Pinocchio normalises (a planar joint's heading, a
    continuous joint's angle), or None when the model has another normalised joint (a
    quaternion): then only ``pinocchio.isNormalized`` checks a configuration."""
    pairs = []
    for j in range(1, model.njoints):
        nq, nv, iq = model.nqs[j], model.nvs[j], model.idx_qs[j]
        if model.joints[j].shortname() == "JointModelPlanar":
            pairs.append(iq + 2)
        elif nq == 2 and nv == 1:
            pairs.append(iq)
        elif nq != nv:
            return None
    return np.array(pairs, dtype=np.int64)


_F8 = np.dtype(np.float64)
_ND = np.ndarray
_NO_G = np.zeros(0)  # no gravity torques to bound (terms())


def _strided(x: np.ndarray) -> np.ndarray:
    """A fresh, writable, aligned float64 copy of vector ``x`` as a strided view (numba types
    it ``'A'``: an entry point resolved on it reads any vector's strides)."""
    return np.repeat(np.asarray(x, dtype=np.float64), 2)[::2]


_gravity = pin.computeGeneralizedGravity
_tuple_new = tuple.__new__  # a named tuple from a tuple, in one call


class _Scratch:
    """One thread's evaluation state of a :class:`Compiled` (its ``scratch()``): the memo —
    ``key`` (q bytes, η bytes) of the last evaluation, its ``crba`` ``M`` and ``rnea`` ``hfull``
    (views into ``data``), its ``v`` and ``a = Ṡη``, ``vetted`` (the key once that state passed
    the public calls' checks) — Pinocchio's ``data`` (``gdata``: the gravity torques'), the
    solver's ``work`` buffer (D₀, h₀, the Cholesky factor …: :func:`~.layout._solver_views`) and
    the projection's ``terms_work`` with its views ``terms_views`` (made once)."""

    __slots__ = ("a", "data", "gdata", "hfull", "key", "M", "terms_views", "terms_work", "v", "vetted", "work")

    def __init__(self, model: pin.Model, layout: Layout) -> None:
        self.data, self.gdata = model.createData(), model.createData()
        self.v, self.a = np.zeros(model.nv), np.zeros(model.nv)
        self.key: tuple[bytes, bytes] | None = None
        self.M: Any = None
        self.hfull: Any = None
        self.vetted: tuple[bytes, bytes] | None = None
        self.work = np.zeros_like(layout.work)
        self.terms_work = np.empty_like(layout.work)
        self.terms_views = _solver_views(layout.ints, self.terms_work)


def compile(
    model: pin.Model,
    form: tuple[np.ndarray, tuple[int, int, int, int] | None] | None,
    B: np.ndarray,
    terms_type: type[tuple] = tuple,
) -> Compiled | None:
    """The compiled reduced dynamics of ``model`` with actuator map ``B`` (nv × nu), or None.

    ``terms_type``: the tuple type :meth:`Compiled.reduced_terms` and
    :meth:`~Compiled.checked_reduced` build their result as (the reduction's named tuple
    ``ReducedTerms``, which this layer does not import).

    ``form``: ``(S0, rot)`` when the velocity map is ``S(q) = S0 R_b(θ)`` (see the module
    doc; ``rot`` = ``(ix, iy, itheta, cos_q_index)`` of a world-frame base, or None), else
    None.  None is returned without numba (the ``mmdyn[fast]`` extra) or without a form:
    the caller then takes its numpy path.  This is the only place that decides.
    """
    if form is None or not HAVE_NUMBA:
        return None
    S0, rot = form
    return Compiled(model, np.asarray(S0, dtype=float), rot, B, terms_type)


class Compiled:
    """Compiled evaluation of the reduced model for a velocity map of the form S₀ R_b(θ).

    Built by :func:`compile`.  Attributes: ``S0`` (nv × n_η), ``rot`` (see :func:`compile`),
    ``B``, ``P0 = S0ᵀ B``, ``square`` (P₀ square and invertible), ``right_inverse`` (P₀ of full
    row rank, square or wide: computed torque in a kernel, through P₀⁻¹ or the pseudo-inverse P₀⁺),
    ``layout`` (:class:`~.layout.Layout`), ``tree`` (:func:`~.layout.tree_indices`, or None),
    ``terms_type`` (see :func:`compile`).

    Thread-safe: what an evaluation writes — the memo, Pinocchio's ``Data``, the work buffers
    — is per thread (:meth:`scratch`); the rest is read-only after construction (``layout.work``
    is not used: each thread's ``scratch().work`` replaces it).
    """

    def __init__(
        self,
        model: pin.Model,
        S0: np.ndarray,
        rot: tuple[int, int, int, int] | None,
        B: np.ndarray,
        terms_type: type[tuple] = tuple,
    ) -> None:
        self.S0, self.rot = S0, rot
        self.terms_type = terms_type
        self.model = model
        self.B = np.asarray(B, dtype=float)
        self.layout = Layout(model, self.S0, self.rot, self.B)
        self.P0 = self.layout.P0
        self.n_eta = self.S0.shape[1]
        self.nq, self.nu = model.nq, self.B.shape[1]
        self.tree = tree_indices(model)
        self._structure: tuple[np.ndarray, np.ndarray] | None = None
        self.square = self.layout.square
        #: P₀ has full row rank (square, or wide: the pseudo-inverse in ``fl``): computed torque in a kernel
        self.right_inverse = self.layout.right_inverse  # the compiled closed loop's computed torque
        self._tau = np.zeros(self.B.shape[1])
        # [nq, n_eta, nu, cos/sin pair indices] (for _inputs_ok), and the layout's ints with them
        # appended (the velocity and solve kernels', see _sizes); no pairs (a quaternion joint:
        # only pinocchio.isNormalized checks such a q): no compiled check, the full checks run
        pairs = _unit_pairs(model)
        self._checkable = pairs is not None
        self._sizes = np.array([model.nq, self.n_eta, self.nu, *([] if pairs is None else pairs)], dtype=np.int64)
        self._ints = np.concatenate([self.layout.ints, self._sizes])
        # the layout's floats with the gravity torques' bound appended (_project_into)
        lay = self.layout
        self._checked_fl = np.append(lay.fl, _gravity_bound(lay.fl, int(lay.ints[Head.NNZ])))
        # entry points (see :func:`~.kernel.entry`), each resolved at its first call
        self._vel_entry: Any = None  # _velocities_into's (evaluate, _checked_evaluate)
        self._solve_entry: Any = None  # _solve's (solve, checked_eta_dot)
        self._into_entry: Any = None  # _project_into's (terms, reduced_terms, checked_reduced)
        # each thread's memo, Pinocchio Data and work buffers (_Scratch), built at its first call
        self._per_thread: PerThread[_Scratch] | Shared[_Scratch] = PerThread(partial(_Scratch, model, self.layout))

    def scratch(self) -> _Scratch:
        """This thread's evaluation state (:class:`_Scratch`: the memo, Pinocchio's ``Data``, the
        work buffers), built at the thread's first call."""
        return self._per_thread.value

    def unshared(self) -> Compiled:
        """A copy whose evaluation state (:meth:`scratch`) is one for every thread, as it was
        before the per-thread state: NOT thread-safe — the baseline for what the per-thread
        state costs (``mmdyn bench``, :mod:`mmdyn.perf.overhead`).  It shares everything else
        (layout, the kernels' entry points) and runs the same code."""
        twin = copy.copy(self)
        twin._per_thread = Shared(self._per_thread.make)
        return twin

    # -------------------------------------------------------------- structure
    def step_layout(self) -> Layout:
        """The layout with the tree coordinates, for the simulation step (needs ``tree``)."""
        if self.tree is None:
            raise MmdynError("this model has a joint that is not 1-DOF after the planar root: no tree coordinates")
        return Layout(self.model, self.S0, self.rot, self.B, tree=self.tree)

    def same_structure(self, other: Compiled | None) -> bool:
        """Whether ``other`` differs from this one at most in masses and inertias (same sizes,
        tree coordinates, velocity map, base rotation and actuators): then one's compiled step
        and kernels serve the other.  False for None or a model without tree coordinates."""
        if other is self:
            return True
        if other is None or self.tree is None or other.tree is None:
            return False
        sa, sb = self._packed(), other._packed()
        return (sa[0].shape == sb[0].shape and sa[1].shape == sb[1].shape
                and bool(np.array_equal(sa[0], sb[0])) and bool(np.array_equal(sa[1], sb[1])))  # fmt: skip

    def _packed(self) -> tuple[np.ndarray, np.ndarray]:
        if self._structure is None:
            lay = self.step_layout()
            self._structure = lay.ints, lay.fl
        return self._structure

    # -------------------------------------------------------------- evaluation
    def evaluate(
        self, q: np.ndarray, eta: np.ndarray, st: _Scratch | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(M, rnea(q, v, Ṡη), v, Ṡη)`` at ``(q, η)``, memoised for this thread's last state
        (in ``st``, default :meth:`scratch`; the arrays are its buffers: valid until this
        thread's next evaluation).  No input checks: ``q`` and ``η`` are arrays; float64 vectors
        take the velocity kernel's entry point, read by their strides, anything else numba's
        dispatcher."""
        if st is None:
            st = self._per_thread.value
        key = (q.tobytes(), eta.tobytes())
        if key == st.key:
            return st.M, st.hfull, st.v, st.a
        v, a = st.v, st.a  # reused: the memo below always describes their content
        st.key = None
        if q.dtype is _F8 and eta.dtype is _F8 and q.ndim == 1 and eta.ndim == 1:
            (self._vel_entry or self._velocity_entry(q, eta, st))(eta, q, self._ints, self.layout.fl, v, a, False)
        else:
            _velocities(eta, q, self.layout.ints, self.layout.fl, v, a)
        st.M = pin.crba(self.model, st.data, q)
        st.hfull = pin.rnea(self.model, st.data, q, v, a)
        st.key = key
        return st.M, st.hfull, v, a

    def _velocity_entry(self, q: np.ndarray, eta: np.ndarray, st: _Scratch) -> Any:
        """:func:`_velocities_into`'s entry point, resolved for fresh (writable, aligned) strided
        vectors: it reads any float64 vector by its strides (and any thread's buffers ``st``)."""
        self._vel_entry = entry(
            _velocities_into, _strided(eta), _strided(q), self._ints, self.layout.fl, st.v, st.a, False
        )
        return self._vel_entry

    def _checked_evaluate(self, st: _Scratch, q: np.ndarray, eta: np.ndarray, key: tuple[bytes, bytes]) -> bool:
        """:meth:`evaluate` of a new state for the public calls, into this thread's ``st``, its
        input checks inside the velocity kernel's call (:func:`_velocities_into`, ``check``):
        False if the state is refused (the memo unchanged), else True, and the memo is marked
        as checked (``st.vetted``).  ``q`` and ``η`` are float64 vectors (the caller's type
        tests); the entry point reads them by their strides and the kernel refuses a
        non-contiguous one."""
        v, a = st.v, st.a
        if (self._vel_entry or self._velocity_entry(q, eta, st))(eta, q, self._ints, self.layout.fl, v, a, True) != 0:
            return False
        st.key = None  # v and a are new
        st.M = pin.crba(self.model, st.data, q)
        st.hfull = pin.rnea(self.model, st.data, q, v, a)
        st.key = st.vetted = key
        return True

    def rotation(self, q: np.ndarray) -> np.ndarray | None:
        """R_b(θ) (n_eta × n_eta), or None when there is no world-frame base column."""
        if self.rot is None:
            return None
        ix, iy, _, ic = self.rot
        c, s = q[ic], q[ic + 1]
        Rb = np.eye(self.n_eta)
        Rb[ix, ix], Rb[ix, iy], Rb[iy, ix], Rb[iy, iy] = c, s, -s, c
        return Rb

    def terms(self, q: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, ...]:
        """``(M, D̄, C̄η + Ḡ, P, S, v, Ṡη)`` in the robot's coordinates (no input checks)."""
        st = self._per_thread.value
        M, hfull, v, a = self.evaluate(q, eta, st)
        v, a = v.copy(), a.copy()
        self._project(st, M, hfull, _NO_G)
        D, h, _, _, _ = st.terms_views
        D = D[:, : self.n_eta].copy()
        Rb = self.rotation(q)
        if Rb is None:
            return M, D, h.copy(), self.P0.copy(), self.S0, v, a
        return M, Rb.T @ D @ Rb, Rb.T @ h, Rb.T @ self.P0, self.S0 @ Rb, v, a

    def _finish(
        self, q: np.ndarray, D: np.ndarray, h: np.ndarray, g: np.ndarray, a: np.ndarray
    ) -> tuple[np.ndarray | None, ...]:
        """``(D̄, None, C̄η, Ḡ, P, S, Ṡη, None)`` as a :attr:`terms_type` — the fields of
        :class:`mmdyn.reduction.ReducedTerms` in its order (no C̄, no passive force) — from a
        projection into ``D``, ``h`` and the gravity torques ``g``:
        :class:`mmdyn.reduction.ReducedDynamics.terms`' numpy expressions."""
        D = D[:, : self.n_eta].copy()
        Rb = self.rotation(q)
        if Rb is None:
            S = self.S0
            G = S.T @ g
            return _tuple_new(self.terms_type, (D, None, h - G, G, self.P0.copy(), S, a.copy(), None))
        S = self.S0 @ Rb
        G = S.T @ g
        return _tuple_new(self.terms_type, (Rb.T @ D @ Rb, None, Rb.T @ h - G, G, Rb.T @ self.P0, S, a.copy(), None))

    def _project(self, st: _Scratch, M: np.ndarray, hfull: np.ndarray, g: np.ndarray) -> int:
        """D₀ and h₀ into this thread's ``st.terms_views``, and whether C̄η is surely finite with
        gravity torques ``g`` (:func:`_project_into`, through its entry point: its arguments are
        Pinocchio's results and the threads' buffers, of fixed types)."""
        ints, fl, project = self.layout.ints, self._checked_fl, self._into_entry
        if project is None:
            project = self._into_entry = entry(_project_into, M, hfull, g, ints, fl, st.terms_work)
        return project(M, hfull, g, ints, fl, st.terms_work)  # type: ignore[no-any-return]

    def reduced_terms(self, q: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray | None, ...]:
        """``(D̄, None, C̄η, Ḡ, P, S, Ṡη, None)`` as a :attr:`terms_type` (:meth:`_finish`) at
        ``(q, η)``, no checks: the compiled evaluation the public ``robot.reduced(q, η,
        coriolis_matrix=False)`` wraps and returns as it is (``mmdyn bench`` times the two).
        Its kernels are called through entry points, as the checked call's are."""
        st = self._per_thread.value
        M, hfull, _, a = self.evaluate(q, eta, st)
        g = _gravity(self.model, st.gdata, q)
        self._project(st, M, hfull, g)  # (its answer is the public call's check)
        D, h, _, _, _ = st.terms_views
        return self._finish(q, D, h, g, a)

    def checked_reduced(self, q: Any, eta: Any) -> tuple[np.ndarray | None, ...] | None:
        """:meth:`reduced_terms` for inputs that need no conversion — contiguous float64
        vectors of the right sizes, finite, ``q`` on the configuration manifold (as
        :func:`mmdyn.dynamics.check_configuration` checks it) — when C̄η is surely finite; else
        None, and the caller's full checks explain the problem (or find C̄η finite after all).

        The boundary check of the public ``reduced``, validated once per state, inside calls
        the evaluation makes anyway: Python tests what a kernel's entry point (:func:`~.kernel.entry`:
        no numba type dispatch) would not — ``ndarray``, float64, one dimension; a new state's
        values and sizes are checked inside the velocity kernel of its evaluation
        (:meth:`_checked_evaluate`), and the memoised state is reused only if it passed them
        (the same bytes: the same values; a strided vector of those bytes reads the same);
        the projection's kernel bounds C̄η (:func:`_project_into`) on every call."""
        if not (
            q.__class__ is _ND and eta.__class__ is _ND and q.dtype is _F8 and eta.dtype is _F8
            and q.ndim == 1 and eta.ndim == 1
        ) or not self._checkable:  # fmt: skip
            return None
        st = self._per_thread.value  # this thread's memo and buffers
        key = (q.tobytes(), eta.tobytes())
        if (st.vetted is not st.key or key != st.key) and not self._checked_evaluate(st, q, eta, key):
            return None
        g = _gravity(self.model, st.gdata, q)
        if self._project(st, st.M, st.hfull, g) != 0:  # C̄η may not be finite: the full path looks
            return None
        D, h, _, _, _ = st.terms_views
        return self._finish(q, D, h, g, st.a)

    def eta_dot(self, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """η̇ in the robot's η coordinates (no input checks: the hot path)."""
        st = self._per_thread.value
        M, hfull, _, _ = self.evaluate(q, eta, st)
        out = np.empty(self.n_eta)
        self.solve(M, hfull, tau, q, out, st)
        return out

    def inputs_ok(self, q: Any, eta: Any) -> bool:
        """Whether ``(q, η)`` need no conversion and pass the checks of
        :func:`mmdyn.dynamics.check_configuration` / ``check_vector`` (see
        :meth:`checked_eta_dot`); False means: run those checks, they explain."""
        if not (q.__class__ is _ND and eta.__class__ is _ND) or not self._checkable:
            return False
        return q.dtype is _F8 and eta.dtype is _F8 and bool(_inputs_ok(q, eta, self._sizes))

    def checked_eta_dot(self, q: Any, eta: Any, tau: Any) -> np.ndarray | None:
        """η̇ for inputs that need no conversion — float64 vectors of the right sizes (a new
        state's contiguous), finite, ``q`` on the configuration manifold (as
        :func:`mmdyn.dynamics.check_configuration` checks it) — when the result is finite;
        else None, and the caller's full checks explain the problem.  The boundary check of
        the public ``eta_dot``, as :meth:`checked_reduced`'s: a new state is checked inside its
        evaluation's velocity kernel (:meth:`_checked_evaluate`) and the memo reused only once it
        passed; the solve's kernel (:func:`_solve`, ``check``, through its entry point after
        Python's type checks; ``q`` and ``τ`` read by their strides) checks τ's size and a
        finite η̇."""
        if not (
            q.__class__ is _ND and eta.__class__ is _ND and tau.__class__ is _ND
            and q.dtype is _F8 and eta.dtype is _F8 and tau.dtype is _F8
            and q.ndim == 1 and eta.ndim == 1 and tau.ndim == 1
        ) or not self._checkable:  # fmt: skip
            return None
        st = self._per_thread.value  # this thread's memo and buffers
        key = (q.tobytes(), eta.tobytes())
        if (st.vetted is not st.key or key != st.key) and not self._checked_evaluate(st, q, eta, key):
            return None
        M, hfull = st.M, st.hfull
        out = np.empty(self.n_eta)
        solve = self._solve_entry or self._solver_entry(M, hfull, tau, q, out, st)
        if solve(M, hfull, tau, q, self._ints, self.layout.fl, st.work, out, True) != 0:
            return None
        return out

    def _solver_entry(
        self, M: np.ndarray, hfull: np.ndarray, tau: np.ndarray, q: np.ndarray, out: np.ndarray, st: _Scratch
    ) -> Any:
        """:func:`_solve`'s entry point, resolved for fresh (writable, aligned) strided ``τ`` and
        ``q``: it reads any float64 vectors by their strides (and any thread's ``st.work``)."""
        self._solve_entry = entry(
            _solve, M, hfull, _strided(tau), _strided(q), self._ints, self.layout.fl, st.work, out, False
        )
        return self._solve_entry

    def solve(
        self,
        M: np.ndarray,
        hfull: np.ndarray,
        tau: np.ndarray,
        q: np.ndarray,
        out: np.ndarray,
        st: _Scratch | None = None,
    ) -> None:
        """η̇ from an evaluation, into ``out``, through this thread's work buffer (``st``, default
        :meth:`scratch`; float64 ``τ`` and ``q`` vectors take the kernel's entry point, read by
        their strides; anything else numba's dispatcher)."""
        if st is None:
            st = self._per_thread.value
        fn: Any = _solve
        if tau.dtype is _F8 and q.dtype is _F8 and tau.ndim == 1 and q.ndim == 1:
            fn = self._solve_entry or self._solver_entry(M, hfull, tau, q, out, st)
        code = fn(M, hfull, tau, q, self._ints, self.layout.fl, st.work, out, False)
        if code == 1:
            raise MmdynError(
                f"the solve got τ of {tau.shape[0]} entries into η̇ of {out.shape[0]}: the robot has {self.nu} "
                f"actuators and {self.n_eta} reduced velocities"
            )
        if code == 2:
            m = self.n_eta
            w = np.linalg.eigvalsh(st.work[:m, :m])
            raise MmdynError(
                f"the reduced inertia D̄ is not positive definite (smallest eigenvalue {w[0]:.3g}): some reduced "
                f"velocity moves no inertia; check the description's masses and inertias"
            )

    def computed_torque(self, q: np.ndarray, eta: np.ndarray, acc: np.ndarray) -> np.ndarray | None:
        """τ with P τ = D̄ a + C̄η + Ḡ (square, invertible P); None if P is not square."""
        if not self.square:
            return None
        st = self._per_thread.value
        M, hfull, _, _ = self.evaluate(q, eta, st)
        lay = self.layout
        tau = np.empty(self._tau.shape[0])
        _computed_torque(M, hfull, acc, q, lay.ints, lay.fl, st.work, tau)
        return tau
