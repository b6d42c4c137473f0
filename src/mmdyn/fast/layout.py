r"""The packed layout the kernels exchange: one named structure instead of positional arrays.

A call into a compiled function costs about 50 ns per array argument, so the kernels take
few, packed arrays:

* ``ints`` (int64) — the header :class:`Head` (sizes, the base rotation's indices, the
  counts of what follows), then the tree-coordinate indices ``iq1, jx1, iq2, jx2`` of the
  1-DOF joints (bounded joints: one q entry; continuous ones: cos, sin), then ``S₀`` in
  compressed columns ``ptr`` (m + 1), ``rows`` (nnz).  :func:`_offsets` gives where each
  array starts.
* ``fl`` (float64) — ``S₀``'s values (nnz), ``P₀ = S₀ᵀB`` (m × nu, by rows), ``P₀⁻¹``
  (nu × m, by rows: P₀⁻¹, the pseudo-inverse P₀⁺ when P₀ is wide of full row rank, else zeros).
* the solver's 2-D work buffer (:func:`solver_shape`): D₀, h₀, the Cholesky factor, a
  right-hand side and the scratch ``T = S₀ᵀM`` as blocks of rows (:func:`_solver_views`).
* the simulation step's 2-D work buffer (:func:`step_shape`): one row each, named by
  :class:`Row` (:func:`_step_views`), the solver's rows last.

:class:`Head` and :class:`Row` are ``IntEnum`` s: numba reads their members as compile-time
constants (the same machine code as bare integers).  Inside a kernel a view (slice) costs
~10 ns of reference counting unless the compiler inlines it, and a reshape more: the view
helpers here are inlined and make their views once, at the top of a kernel.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
import pinocchio as pin

from .kernel import kernel

__all__ = ["Head", "Row", "Layout", "solver_shape", "step_shape", "tree_indices"]


class Head(IntEnum):
    """The header of ``ints``: its first :attr:`SIZE` entries."""

    NX = 0  #: tree coordinates (= nv)
    NQ = 1  #: Pinocchio configuration size
    NV = 2  #: tree velocity size
    M = 3  #: reduced velocities n_η
    NU = 4  #: actuators
    IX = 5  #: η index of the world-frame base's x rate (-1: no base rotation R_b)
    IY = 6  #: … its y rate
    IT = 7  #: … its heading rate
    IC = 8  #: q index of the base's cos θ (sin θ follows)
    N1 = 9  #: bounded 1-DOF joints (iq1, jx1 entries)
    N2 = 10  #: continuous joints (iq2, jx2 entries)
    NNZ = 11  #: non-zeros of S₀
    SIZE = 12  #: the header's length


class Row(IntEnum):
    """The rows of the simulation step's work buffer (:func:`_step_views`)."""

    S = 0  #: the state s = [x | η]
    TAU = 1  #: the held torque
    K = 2  #: the four RK4 stage rates k₁…k₄ (rows K … K+3)
    Y = 6  #: the stage's state y = s + c·k
    Q = 7  #: the stage's configuration q = to_q(y) (Pinocchio reads it in place)
    V = 8  #: the stage's tree velocity v = S η
    A = 9  #: the stage's Ṡη
    DT = 10  #: [dt/2, dt]
    MON = 11  #: the packed divergence checks (:func:`mmdyn.fast.checks.problem`)
    FL = 12  #: the layout's floats ``fl``
    ACC = 13  #: a control law's reduced acceleration (the compiled closed loop's)
    SOLVER = 14  #: the solver's rows start here (:func:`solver_shape`)


@kernel(inline=True)
def _offsets(ints: np.ndarray) -> tuple[int, int, int, int, int, int]:
    """Where the packed int layout's arrays start: (iq1, jx1, iq2, jx2, ptr, rows).

    The kernels index ``ints`` at these offsets directly: a view (slice) costs ~10 ns in a
    compiled function (reference counting), more than the loops it would serve here.
    """
    n1, n2, m = ints[Head.N1], ints[Head.N2], ints[Head.M]
    o_iq1 = Head.SIZE
    o_jx1 = o_iq1 + n1
    o_iq2 = o_jx1 + n1
    o_jx2 = o_iq2 + n2
    o_ptr = o_jx2 + n2
    o_rows = o_ptr + m + 1
    return o_iq1, o_jx1, o_iq2, o_jx2, o_ptr, o_rows


def solver_shape(m: int, nv: int) -> tuple[int, int]:
    """Shape of the solver's float work buffer (see :func:`_solver_views`)."""
    return 3 * m + 2, max(m, nv)


@kernel(inline=True)
def _solver_views(ints: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, ...]:
    """(D, h, L, rhs, T) views of the solver's work buffer ``w`` (2-D, :func:`solver_shape`):
    D₀ and h₀ of the last projection, the Cholesky factor, a right-hand side and the m × nv
    scratch T = S₀ᵀ M.  Blocks of whole rows (m × the buffer's width, of which the first m,
    or nv for T, are used): views without a reshape, and C-contiguous for the compiler."""
    m = ints[Head.M]
    return w[:m], w[3 * m, :m], w[m : 2 * m], w[3 * m + 1, :m], w[2 * m : 3 * m]


@kernel(inline=True)
def _step_views(ints: np.ndarray, W: np.ndarray) -> tuple[np.ndarray, ...]:
    """(s, τ, K, y, q, v, a, fl, solver work): the views of the step's work buffer ``W``
    (one row each, K four whole rows of which the first n = nx + n_eta entries are used, the
    solver's rows whole).  Rows, so no view needs a reshape; whole rows keep the 2-D views
    C-contiguous, so every caller hands the helpers the same array types (one compiled
    version each, not one per layout)."""
    nq, nv, nu = ints[Head.NQ], ints[Head.NV], ints[Head.NU]
    n = ints[Head.NX] + ints[Head.M]
    return (W[Row.S, :n], W[Row.TAU, :nu], W[Row.K : Row.K + 4], W[Row.Y, :n], W[Row.Q, :nq],
            W[Row.V, :nv], W[Row.A, :nv], W[Row.FL], W[Row.SOLVER:])  # fmt: skip


def step_shape(ints: np.ndarray, fl: np.ndarray, solver: tuple[int, int], mon: int) -> tuple[int, int]:
    """Shape of the step's work buffer of :func:`_step_views` (``solver``: the solver work's
    shape, ``mon``: the packed checks' length)."""
    n = int(ints[Head.NX] + ints[Head.M])
    width = max(n, int(ints[Head.NQ]), int(ints[Head.NV]), int(ints[Head.NU]), solver[1], 2, mon, fl.shape[0])
    return Row.SOLVER + solver[0], width


def tree_indices(model: pin.Model) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """``(iq1, jx1, iq2, jx2)``: the q indices of the bounded 1-DOF joints after the planar
    root and their tree-coordinate indices, then the same for the continuous joints (their
    cos; sin follows) — as :class:`mmdyn.simulation.TreeCoordinates` builds them; None if a
    joint has another number of degrees of freedom (no tree coordinates)."""
    idx_q, kinds = [], []
    for j in range(2, model.njoints):
        if model.nvs[j] != 1:
            return None
        idx_q.append(model.idx_qs[j])
        kinds.append(model.nqs[j])  # 1: angle/position, 2: cos/sin (continuous)
    iq = np.array(idx_q, dtype=int)
    cont = np.array(kinds) == 2
    return iq[~cont], 3 + np.flatnonzero(~cont), iq[cont], 3 + np.flatnonzero(cont)


class Layout:
    """The packed arrays the kernels read (see the module docstring).

    ``rot``: ``(ix, iy, itheta, cos_q_index)`` of a world-frame base rotation, or None.
    ``tree`` (optional): :func:`tree_indices` — for the simulation prelude.
    """

    def __init__(
        self,
        model: pin.Model,
        S0: np.ndarray,
        rot: tuple[int, int, int, int] | None,
        B: np.ndarray,
        tree: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None,
    ) -> None:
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
        rank = np.linalg.matrix_rank(P0)
        self.square = P0.shape[0] == P0.shape[1] and rank == m
        #: P₀ has full row rank m (square, or wide: more actuators than η): ``fl`` holds a right
        #: inverse (P₀⁻¹, or the pseudo-inverse P₀⁺: the minimum-norm computed torque, as lstsq)
        self.right_inverse = bool(rank == m and nu >= m)
        P0inv = np.linalg.inv(P0) if self.square else np.linalg.pinv(P0) if self.right_inverse else np.zeros((nu, m))
        self.fl = np.concatenate([vals, P0.ravel(), P0inv.ravel()])
        self.P0 = P0
        self.work = np.zeros(solver_shape(m, model.nv))
