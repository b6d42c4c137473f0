r"""The compiled optimal-control node: one RK4 + zero-order-hold step, its Jacobians and a
packed least-squares cost, for crocoddyl's ``calc``/``calcDiff``.

The step is :class:`~.step.FastZOHStep`'s (``ẋ = W(θ) S(q) η``, ``η̇ = D̄⁻¹(Pτ - C̄η - Ḡ)``,
the same kernels :func:`~.step._prelude`, :func:`~.reduced._project` and
:func:`~.reduced._solve_projected`), and its Jacobians are the chain rule of
:class:`mmdyn.simulation.derivatives.StepDerivatives` through the four stages,
``∂k_i = J_i (I + c_i h ∂k_{i-1})`` (+ ``B_i`` for τ), with the stage Jacobian

.. math::
    J = \begin{bmatrix} W\,\partial_q(S\eta)\,W^{-1} + (W'v)\,e_\theta^T & W S \\
        \partial_q f\, W^{-1} & \partial_\eta f \end{bmatrix}, \qquad
    B = \begin{bmatrix} 0 \\ \partial_\tau f\end{bmatrix}

(``∂_q(Sη)`` has one column, θ's, for ``S = S₀R_b(θ)``, none for a constant S₀; ``∂f``
from :func:`~.derivatives._derivatives` through the stage's own Cholesky factor of D₀).

What crosses from Python, per node: ``calc`` — one kernel to load ``(s, τ)``, then per stage
``pinocchio.crba``, ``pinocchio.rnea`` and one kernel (:func:`_stage`: projection, solve,
the stage's tree rates kept for the derivative, the next stage's prelude; the last one also
the new state, written into crocoddyl's ``xnext`` in place, and the cost); ``calcDiff`` —
one kernel checking that the buffers hold this ``(s, τ)`` (else the stages are redone),
then per stage ``pinocchio.computeRNEADerivatives`` at the stage's ``(q, v, v̇)`` and one
kernel (:func:`_jacobian`; the last also writes ``F_x``, ``F_u`` and the cost derivatives
into crocoddyl's matrices in place).  Each node data has its own buffers
(:class:`NodeBuffers`) and Pinocchio ``Data``.

The cost kernels evaluate a **packed** cost ``½ Σ_k w_k r_k²`` with ``r_k = z[c_k] - t_k``
over ``z = [s, u]`` (``r_k`` wrapped to (-π, π] where flagged): every selection and torque
cost of :mod:`mmdyn.ocp.costs` is one (their Gauss-Newton Hessian is constant, diagonal).

:func:`node_for` decides: a :class:`FastNode` for a robot with a compiled form and tree
coordinates, else None (the caller's plain path).  Tests: ``tests/test_ocp_node.py``
(equal to the plain path to 1e-12, against finite differences).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import DimensionError
from .derivatives import _derivatives, _tree_rates
from .kernel import entry, kernel
from .layout import Head, Row, _offsets, _solver_views, _step_views, step_shape
from .reduced import _project, _solve_projected
from .step import _prelude, compiled_of

__all__ = ["FastNode", "NodeBuffers", "node_for", "pack_cost"]


@kernel(inline=True)
def _stage_rows(ints: np.ndarray) -> tuple[int, int]:
    """Where a stage's block of ``G`` keeps its tree rates (5 rows) and its q (1 row)."""
    m = ints[Head.M]
    return 3 * m + 2, 3 * m + 7


@kernel
def _load(s_in: np.ndarray, tau_in: np.ndarray, ints: np.ndarray, W: np.ndarray) -> bool:
    """``s``, ``τ`` into the work buffer and the first stage's prelude; False (nothing done)
    if a size is wrong."""
    s, tau, K, y, q, v, a, fl, _ = _step_views(ints, W)
    if s_in.shape[0] != s.shape[0] or tau_in.shape[0] != tau.shape[0]:
        return False
    for r in range(s.shape[0]):
        s[r] = s_in[r]
    for r in range(tau.shape[0]):
        tau[r] = tau_in[r]
    _prelude(s, K[0], 0.0, K[0], y, q, v, a, ints, fl)
    return True


@kernel
def _holds(s_in: np.ndarray, tau_in: np.ndarray, ints: np.ndarray, W: np.ndarray) -> bool:
    """Whether the work buffer holds exactly ``(s, τ)`` (same sizes, same values)."""
    s, tau = _step_views(ints, W)[:2]
    if s_in.shape[0] != s.shape[0] or tau_in.shape[0] != tau.shape[0]:
        return False
    for r in range(s.shape[0]):
        if s[r] != s_in[r]:
            return False
    for r in range(tau.shape[0]):
        if tau[r] != tau_in[r]:
            return False
    return True


@kernel
def _packed_cost(s: np.ndarray, u: np.ndarray, ci: np.ndarray, cf: np.ndarray, r: np.ndarray) -> float:
    """``½ Σ_k w_k r_k²`` of the packed cost (``ci``: rows ``(column of z = [s, u], wrap)``;
    ``cf``: rows ``(weight, target)``, one column per residual) with the residuals into ``r``.
    The terms are summed cost by cost (``ci[k, 2]``: the cost each row belongs to), as
    the costs' own ``value`` does."""
    n = s.shape[0]
    total = 0.0
    part = 0.0
    nr = ci.shape[0]
    for k in range(nr):
        c = ci[k, 0]
        z = s[c] if c < n else u[c - n]
        rk = z - cf[1, k]
        if ci[k, 1] != 0:
            rk = np.pi - np.mod(np.pi - rk, 2.0 * np.pi)
        r[k] = rk
        part += cf[0, k] * rk * rk
        if k == nr - 1 or ci[k + 1, 2] != ci[k, 2]:
            total += 0.5 * part
            part = 0.0
    return total


@kernel
def _stage(M: np.ndarray, hfull: np.ndarray, i: int, ints: np.ndarray, W: np.ndarray, G: np.ndarray) -> bool:
    """Stage ``i`` (0, 1, 2) from its ``crba``/``rnea``: η̇ into ``K[i]`` through stage i's own
    solver block of ``G`` (its Cholesky factor kept for the derivative), the stage's tree rates
    and q kept beside it, then the prelude of stage i + 1.  False if D̄ is not positive definite."""
    s, tau, K, y, q, v, a, fl, _ = _step_views(ints, W)
    g = G[i]
    D, h, L, rhs, T = _solver_views(ints, g)
    nx, m, nq = ints[Head.NX], ints[Head.M], ints[Head.NQ]
    _project(M, hfull, ints, fl, D, h, T)
    ki = K[i]
    if not _solve_projected(tau, q, ints, fl, D, h, L, rhs, ki[nx : nx + m]):
        return False
    o_va, o_q = _stage_rows(ints)
    _tree_rates(q, y[nx : nx + m], ki[nx : nx + m], ints, fl, g[o_va : o_va + 5])
    gq = g[o_q]
    for r in range(nq):
        gq[r] = q[r]
    c = W[Row.DT, 1] if i == 2 else W[Row.DT, 0]
    _prelude(s, ki, c, K[i + 1], y, q, v, a, ints, fl)
    return True


@kernel
def _last_stage(
    M: np.ndarray,
    hfull: np.ndarray,
    ints: np.ndarray,
    W: np.ndarray,
    G: np.ndarray,
    out: np.ndarray,
    ci: np.ndarray,
    cf: np.ndarray,
) -> float:
    """Stage 4 (as :func:`_stage`), then ``out = s + dt/6 (k₁ + 2k₂ + 2k₃ + k₄)`` and the packed
    cost at ``(s, τ)``; NaN if D̄ is not positive definite (``out`` untouched) or the new
    state is not finite."""
    s, tau, K, y, q, v, a, fl, _ = _step_views(ints, W)
    g = G[3]
    D, h, L, rhs, T = _solver_views(ints, g)
    nx, m, nq = ints[Head.NX], ints[Head.M], ints[Head.NQ]
    _project(M, hfull, ints, fl, D, h, T)
    k3 = K[3]
    if not _solve_projected(tau, q, ints, fl, D, h, L, rhs, k3[nx : nx + m]):
        return np.nan
    o_va, o_q = _stage_rows(ints)
    _tree_rates(q, y[nx : nx + m], k3[nx : nx + m], ints, fl, g[o_va : o_va + 5])
    gq = g[o_q]
    for r in range(nq):
        gq[r] = q[r]
    dt = W[Row.DT, 1]
    finite = True
    for j in range(s.shape[0]):
        x = s[j] + (dt / 6.0) * (K[0, j] + 2.0 * K[1, j] + 2.0 * K[2, j] + K[3, j])
        out[j] = x
        finite = finite and np.isfinite(x)
    cost = _packed_cost(s, tau, ci, cf, W[Row.Y])  # (the row y: free scratch now)
    return cost if finite else np.nan


@kernel(inline=True)
def _stage_jacobian(
    dq: np.ndarray, dv: np.ndarray, i: int, ints: np.ndarray, W: np.ndarray, G: np.ndarray, J: np.ndarray
) -> None:
    """``∂k_i = J_i Y + [0 | B_i]`` with ``Y = [I | 0] + c_i h ∂k_{i-1}`` (``∂k``: n × (n + nu),
    state then torque columns) into J's block ``i % 2`` (``∂k_{i-1}`` is the other one,
    overwritten by Y), from the stage's RNEA derivatives ``dq``, ``dv``.  Blocks of J: two
    for ∂k, the sum ``∂k₁ + 2∂k₂ + 2∂k₃`` (rows 2n…3n), X = [∂f/∂q, ∂f/∂η, ∂f/∂τ] (m rows)."""
    nx, m, nu = ints[Head.NX], ints[Head.M], ints[Head.NU]
    n = nx + m
    wd = n + nu
    fl = W[Row.FL]
    g = G[i]
    o_va, o_q = _stage_rows(ints)
    va = g[o_va : o_va + 5]
    q = g[o_q]
    X = J[3 * n : 3 * n + m]
    _derivatives(dq, dv, va, ints, fl, g, X)
    c, sn = q[2], q[3]
    for r in range(m):  # ∂f/∂q W⁻¹ (the base's world-frame x, y columns)
        x0, x1 = X[r, 0], X[r, 1]
        X[r, 0] = c * x0 - sn * x1
        X[r, 1] = sn * x0 + c * x1
    # the θ column of ∂ẋ/∂x: u = W ∂_θ(S η) + W' v (the only non-zero column of that block)
    o_ptr, o_rows = _offsets(ints)[4:]
    ix, iy = ints[Head.IX], ints[Head.IY]
    u = W[Row.A]  # scratch (the prelude rewrites it before any use)
    for r in range(nx):
        u[r] = 0.0
    cb, sb = 1.0, 0.0
    if ix >= 0:
        cb, sb = q[ints[Head.IC]], q[ints[Head.IC] + 1]
        ex, ey = va[4, 2], va[4, 3]
        rx, ry = -sb * ex + cb * ey, -cb * ex - sb * ey
        for k in range(ints[o_ptr + ix], ints[o_ptr + ix + 1]):
            u[ints[o_rows + k]] += fl[k] * rx
        for k in range(ints[o_ptr + iy], ints[o_ptr + iy + 1]):
            u[ints[o_rows + k]] += fl[k] * ry
        u0, u1 = u[0], u[1]
        u[0] = c * u0 - sn * u1
        u[1] = sn * u0 + c * u1
    v = va[0]
    u[0] += -sn * v[0] - c * v[1]
    u[1] += c * v[0] - sn * v[1]
    dst = J[(i % 2) * n : (i % 2) * n + n]
    Y = J[((i + 1) % 2) * n : ((i + 1) % 2) * n + n]
    if i == 0:
        for r in range(n):
            for col in range(wd):
                Y[r, col] = 0.0
            Y[r, r] = 1.0
    else:
        ch = W[Row.DT, 1] if i == 3 else W[Row.DT, 0]
        for r in range(n):
            Yr = Y[r]
            for col in range(wd):
                Yr[col] *= ch
            Yr[r] += 1.0
    # x rows: W S₀ R_b Y[η] (R_b mixes the base's x, y rows of Y[η]; W the tree's x, y), + u Y[θ]
    for r in range(nx):
        dr = dst[r]
        for col in range(wd):
            dr[col] = 0.0
    for j in range(m):
        yj = Y[nx + j]
        for k in range(ints[o_ptr + j], ints[o_ptr + j + 1]):
            r, val = ints[o_rows + k], fl[k]
            dr = dst[r]
            if j == ix:
                yo = Y[nx + iy]
                for col in range(wd):
                    dr[col] += val * (cb * yj[col] + sb * yo[col])
            elif j == iy:
                yo = Y[nx + ix]
                for col in range(wd):
                    dr[col] += val * (-sb * yo[col] + cb * yj[col])
            else:
                for col in range(wd):
                    dr[col] += val * yj[col]
    d0, d1 = dst[0], dst[1]
    y2 = Y[2]
    for col in range(wd):
        a0, a1 = d0[col], d1[col]
        d0[col] = c * a0 - sn * a1
        d1[col] = sn * a0 + c * a1
    for r in range(nx):
        ur = u[r]
        if ur != 0.0:
            dr = dst[r]
            for col in range(wd):
                dr[col] += ur * y2[col]
    # η rows: [∂f/∂q W⁻¹ | ∂f/∂η] Y + [0 | ∂f/∂τ]
    for r in range(m):
        dr = dst[nx + r]
        xr = X[r]
        for col in range(n):
            dr[col] = 0.0
        for col in range(nu):
            dr[n + col] = xr[n + col]
        for k in range(n):
            xk = xr[k]
            if xk != 0.0:
                yk = Y[k]
                for col in range(wd):
                    dr[col] += xk * yk[col]
    # the weighted sum ∂k₁ + 2∂k₂ + 2∂k₃ (stage 4 is added in _last_jacobian)
    A = J[2 * n : 3 * n]
    if i == 0:
        for r in range(n):
            for col in range(wd):
                A[r, col] = dst[r, col]
    elif i < 3:
        for r in range(n):
            for col in range(wd):
                A[r, col] += 2.0 * dst[r, col]


@kernel
def _jacobian(dq: np.ndarray, dv: np.ndarray, i: int, ints: np.ndarray, W: np.ndarray, G: np.ndarray, J: np.ndarray
              ) -> None:  # fmt: skip
    """Stage ``i`` (0, 1, 2) of the Jacobians (:func:`_stage_jacobian`)."""
    _stage_jacobian(dq, dv, i, ints, W, G, J)


@kernel
def _last_jacobian(
    dq: np.ndarray,
    dv: np.ndarray,
    ints: np.ndarray,
    W: np.ndarray,
    G: np.ndarray,
    J: np.ndarray,
    Fx: np.ndarray,
    Fu: np.ndarray,
    ci: np.ndarray,
    cf: np.ndarray,
    Lx: np.ndarray,
    Lu: np.ndarray,
    Lxx: np.ndarray,
    Luu: np.ndarray,
    Lxu: np.ndarray,
) -> None:
    """Stage 4 of the Jacobians, then ``F_x = I + h/6 (∂k₁ + 2∂k₂ + 2∂k₃ + ∂k₄)``,
    ``F_u = h/6 (…)`` and the packed cost's Gauss-Newton derivatives at ``(s, τ)``."""
    _stage_jacobian(dq, dv, 3, ints, W, G, J)
    nx, m, nu = ints[Head.NX], ints[Head.M], ints[Head.NU]
    n = nx + m
    d4 = J[n : 2 * n]
    A = J[2 * n : 3 * n]
    h6 = W[Row.DT, 1] / 6.0
    for r in range(n):
        ar, dr = A[r], d4[r]
        for col in range(n):
            Fx[r, col] = h6 * (ar[col] + dr[col])
        Fx[r, r] += 1.0
        for col in range(nu):
            Fu[r, col] = h6 * (ar[n + col] + dr[n + col])
    s, tau = _step_views(ints, W)[:2]
    _cost_derivatives(s, tau, ci, cf, W[Row.Y], Lx, Lu, Lxx, Luu, Lxu)


@kernel(inline=True)
def _cost_derivatives(
    s: np.ndarray,
    u: np.ndarray,
    ci: np.ndarray,
    cf: np.ndarray,
    r: np.ndarray,
    Lx: np.ndarray,
    Lu: np.ndarray,
    Lxx: np.ndarray,
    Luu: np.ndarray,
    Lxu: np.ndarray,
) -> None:
    """The packed cost's ``L_x``, ``L_u`` (``Rᵀ W r``) and its constant Gauss-Newton Hessians
    (``Rᵀ W R``: the weights on the diagonal; ``L_xu = 0``)."""
    n = s.shape[0]
    _packed_cost(s, u, ci, cf, r)
    for a in range(Lx.shape[0]):
        Lx[a] = 0.0
        for b in range(Lxx.shape[1]):
            Lxx[a, b] = 0.0
        for b in range(Lxu.shape[1]):
            Lxu[a, b] = 0.0
    for a in range(Lu.shape[0]):
        Lu[a] = 0.0
        for b in range(Luu.shape[1]):
            Luu[a, b] = 0.0
    for k in range(ci.shape[0]):
        c, w = ci[k, 0], cf[0, k]
        if c < n:
            Lx[c] += w * r[k]
            Lxx[c, c] += w
        else:
            Lu[c - n] += w * r[k]
            Luu[c - n, c - n] += w


@kernel
def _terminal(
    s: np.ndarray, ci: np.ndarray, cf: np.ndarray, r: np.ndarray, Lx: np.ndarray, Lxx: np.ndarray, grad: bool
) -> float:
    """A terminal node's packed cost at ``s`` (no control), and with ``grad`` its ``L_x``,
    ``L_xx`` into the given arrays (then it returns 0)."""
    u = r[:0]
    if not grad:
        return _packed_cost(s, u, ci, cf, r)
    e = np.empty((0, 0))
    _cost_derivatives(s, u, ci, cf, r, Lx, u, Lxx, e, Lxx[:, :0])
    return 0.0


def pack_cost(
    rows: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]], scale: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(ci, cf)`` of the packed cost from its parts ``(columns of z = [s, u], wrap flags,
    weights, targets)``, one per cost, the weights times ``scale``."""
    if not rows:
        return np.zeros((0, 3), dtype=np.int64), np.zeros((2, 0))
    ci = np.concatenate([np.column_stack([c, wr, np.full(len(c), k)]) for k, (c, wr, _, _) in enumerate(rows)]).astype(
        np.int64
    )
    cf = np.vstack([np.concatenate([w for _, _, w, _ in rows]) * float(scale), np.concatenate([t for *_, t in rows])])
    return np.ascontiguousarray(ci), np.ascontiguousarray(cf)


class NodeBuffers:
    """One node data's buffers: the step's work buffer ``W`` (:class:`~.layout.Row`), the four
    stages' blocks ``G`` (solver rows, tree rates, q), the Jacobians' ``J``, Pinocchio ``Data``,
    the persistent views Pinocchio reads, ``ok`` (the buffers hold a successful step) and
    ``node`` (the :class:`FastNode` they belong to: its node step and sizes)."""

    def __init__(self, node: FastNode, residuals: int) -> None:
        self.node = node
        ints, fl = node.ints, node.layout.fl
        m, nv, nq, n, nu = node.m, node.nv, node.nq, node.n, node.nu
        shape = step_shape(ints, fl, node.layout.work.shape, 1)
        self.W = np.zeros((shape[0], max(shape[1], residuals)))  # (the row Y is the cost's residuals' scratch)
        self.W[Row.DT, :2] = 0.5 * node.dt, node.dt
        self.W[Row.FL, : fl.shape[0]] = fl
        self.G = np.zeros((4, 3 * m + 8, max(m, nv, nq, 5)))
        self.J = np.zeros((3 * n + m, n + nu))
        self.data = node.model.createData()
        _, _, _, _, self.q, self.v, self.a, _, _ = _step_views(ints, self.W)
        o_va = 3 * m + 2
        self.stages = [(self.G[i, o_va + 5, :nq], self.G[i, o_va, :nv], self.G[i, o_va + 1, :nv]) for i in range(4)]
        self.xnext = np.zeros(n)  # a scratch xnext (calcDiff redoing the stages)
        self.ok = False


class FastNode:
    """The compiled node of a robot (see the module docstring): :meth:`value` (calc) and
    :meth:`jacobians` (calcDiff) on a :class:`NodeBuffers` each data owns."""

    def __init__(self, robot: Any, dt: float) -> None:
        fast = compiled_of(robot)
        self.robot, self.fast, self.dt = robot, fast, float(dt)
        self.model = robot.model
        self.layout = fast.step_layout()  # type: ignore[union-attr]  # node_for checked it
        ints = self.layout.ints
        # _derivatives reads the θ tangent direction last (the planar root's heading: 2)
        self.ints = ints if fast.rot is None else np.append(ints, np.int64(2))  # type: ignore[union-attr]
        self.nx, self.nv, self.nq = int(ints[Head.NX]), int(ints[Head.NV]), int(ints[Head.NQ])
        self.m, self.nu = int(ints[Head.M]), int(ints[Head.NU])
        self.n = self.nx + self.m
        self._entries: dict[str, Any] = {}

    def buffers(self, residuals: int) -> NodeBuffers:
        """New buffers for one node data whose packed cost has ``residuals`` rows."""
        return NodeBuffers(self, residuals)

    def _entry(self, fn: Any, *args: Any) -> Any:
        run = self._entries.get(fn.__name__)
        if run is None:
            run = self._entries[fn.__name__] = entry(fn, *args)
        return run

    def value(self, b: NodeBuffers, s: np.ndarray, tau: np.ndarray, out: np.ndarray, ci: np.ndarray, cf: np.ndarray
              ) -> float:  # fmt: skip
        """The step from ``(s, τ)`` into ``out`` and the packed cost ``(ci, cf)`` there: the cost,
        NaN if the step failed (D̄ not positive definite: ``out`` untouched; a non-finite state)."""
        b.ok = False
        if not _load(s, tau, self.ints, b.W):
            raise DimensionError(
                f"the node needs a state of {self.n} entries (x: {self.nx}, η: {self.m}) and {self.nu} torques, "
                f"got {np.shape(s)} and {np.shape(tau)}"
            )
        model, data, q, v, a, ints, W, G = self.model, b.data, b.q, b.v, b.a, self.ints, b.W, b.G
        crba, rnea = pin.crba, pin.rnea
        M = crba(model, data, q)
        h = rnea(model, data, q, v, a)
        stage = self._entries.get("_stage") or self._entry(_stage, M, h, 0, ints, W, G)
        if not (stage(M, h, 0, ints, W, G)
                and stage(crba(model, data, q), rnea(model, data, q, v, a), 1, ints, W, G)
                and stage(crba(model, data, q), rnea(model, data, q, v, a), 2, ints, W, G)):  # fmt: skip
            return float("nan")
        M, h = crba(model, data, q), rnea(model, data, q, v, a)
        last = self._entries.get("_last_stage") or self._entry(_last_stage, M, h, ints, W, G, out, ci, cf)
        cost = float(last(M, h, ints, W, G, out, ci, cf))
        b.ok = cost == cost
        return cost

    def jacobians(
        self,
        b: NodeBuffers,
        s: np.ndarray,
        tau: np.ndarray,
        out: tuple[np.ndarray, ...],
        ci: np.ndarray,
        cf: np.ndarray,
    ) -> bool:
        """``F_x``, ``F_u`` and the packed cost's ``L_x, L_u, L_xx, L_uu, L_xu`` at ``(s, τ)``
        into ``out`` (those seven arrays, in that order), reusing the stages of the last
        :meth:`value` if it was at this very ``(s, τ)``; False if the step fails there."""
        ints, W, G, J = self.ints, b.W, b.G, b.J
        if not (b.ok and _holds(s, tau, ints, W)):
            self.value(b, s, tau, b.xnext, ci, cf)
            if not b.ok:
                return False
        model, data = self.model, b.data
        rd = pin.computeRNEADerivatives
        st = b.stages
        dq, dv, _ = rd(model, data, *st[0])
        jac = self._entries.get("_jacobian") or self._entry(_jacobian, dq, dv, 0, ints, W, G, J)
        jac(dq, dv, 0, ints, W, G, J)
        dq, dv, _ = rd(model, data, *st[1])
        jac(dq, dv, 1, ints, W, G, J)
        dq, dv, _ = rd(model, data, *st[2])
        jac(dq, dv, 2, ints, W, G, J)
        dq, dv, _ = rd(model, data, *st[3])
        last = self._entries.get("_last_jacobian") or self._entry(_last_jacobian, dq, dv, ints, W, G, J, *out[:2],
                                                                  ci, cf, *out[2:])  # fmt: skip
        last(dq, dv, ints, W, G, J, out[0], out[1], ci, cf, *out[2:])
        return True

    def terminal(self, s: np.ndarray, ci: np.ndarray, cf: np.ndarray, Lx: np.ndarray, Lxx: np.ndarray, grad: bool
                 ) -> float:  # fmt: skip
        """A terminal node's packed cost at ``s`` (``grad``: its ``L_x``, ``L_xx`` into the arrays)."""
        if np.shape(s) != (self.n,):
            raise DimensionError(
                f"the node needs a state of {self.n} entries (x: {self.nx}, η: {self.m}), got {np.shape(s)}"
            )
        return float(_terminal(s, ci, cf, np.empty(ci.shape[0]), Lx, Lxx, grad))


def node_for(robot: Any, dt: float) -> FastNode | None:
    """The compiled node of ``robot`` (its compiled form with tree coordinates and, with a
    world-frame base rotation, its heading at the planar root's q[2:4]), else None."""
    fast = compiled_of(robot)
    if fast is None or fast.tree is None or (fast.rot is not None and fast.rot[3] != 2):
        return None
    return FastNode(robot, dt)
