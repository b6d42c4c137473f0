r"""The fast simulation step: RK4 with zero-order hold, fused around Pinocchio's calls.

Same physics as :class:`~.step.ZOHStep` over :class:`~.step.StateRate` with the robot as
its own plant — ``ẋ = W(θ) S(q) η``, ``η̇ = D̄⁻¹(Pτ - C̄η - Ḡ)`` from
:mod:`mmdyn.reduction.fast` — but each RK4 stage is four calls:

``pinocchio.crba``, ``pinocchio.rnea(q, v, Ṡη)`` and one compiled kernel that solves the
stage's ``η̇`` (projection + Cholesky) and prepares the next stage: its state
``y = s + c·k``, configuration ``q = to_q(x)``, tree velocity ``v = S(q) η``, ``Ṡη`` and
``ẋ = W(θ) v`` (the last kernel combines the four stages instead).

The first stage is at the step's start state, where the controller has just evaluated
the same ``crba``/``rnea`` (computed torque): that evaluation is shared through the
memo of :class:`~mmdyn.reduction.fast.FastReduced`, provided the controller was given
``q = step.q_of(s)`` (the runner does this).  Results equal the reference path
(:class:`~.step.ZOHStep`) to rounding; tests check ≤ 1e-12.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..exceptions import MmdynError
from ..reduction.fast import _NQ, _NV, _NX, Layout, _eta_dot, _parts, _velocities, njit
from .coordinates import TreeCoordinates

__all__ = ["FastZOHStep", "fast_step_for"]


@njit(cache=True)
def _to_q(y, ints, q):
    """q = to_q(y[:nx]) (the numba twin of TreeCoordinates.to_q)."""
    iq1, jx1, iq2, jx2, _, _ = _parts(ints)
    q[0] = y[0]
    q[1] = y[1]
    q[2] = np.cos(y[2])
    q[3] = np.sin(y[2])
    for m in range(iq1.shape[0]):
        q[iq1[m]] = y[jx1[m]]
    for m in range(iq2.shape[0]):
        q[iq2[m]] = np.cos(y[jx2[m]])
        q[iq2[m] + 1] = np.sin(y[jx2[m]])


@njit(cache=True)
def _prelude(s, k, c, ints, fl, work, sdot):
    """work = [y | q | v | a] with y = s + c k, q = to_q(y), v = S η, a = Ṡη; sdot[:nx] = W(θ) v."""
    n = s.shape[0]
    nx, nq, nv = ints[_NX], ints[_NQ], ints[_NV]
    y = work[:n]
    q = work[n : n + nq]
    v = work[n + nq : n + nq + nv]
    a = work[n + nq + nv : n + nq + 2 * nv]
    for i in range(n):
        y[i] = s[i] + c * k[i]
    _to_q(y, ints, q)
    _velocities(y[nx:], q, ints, fl, v, a)
    for i in range(nx):
        sdot[i] = v[i]
    sdot[0] = q[2] * v[0] - q[3] * v[1]
    sdot[1] = q[3] * v[0] + q[2] * v[1]


@njit(cache=True)
def _solve_then_prelude(M, hfull, tau, s, K, i, c, ints, fl, W):
    """K[i, nx:] = η̇ at the current stage; then the next stage's prelude (y = s + c K[i] ...)
    into W = [y | q | v | a | solver work] and K[i + 1, :nx].  False if D̄ is not SPD."""
    n = s.shape[0]
    nx, nq, nv = ints[_NX], ints[_NQ], ints[_NV]
    if not _eta_dot(M, hfull, tau, W[n : n + nq], ints, fl, W[n + nq + 2 * nv :], K[i, nx:]):
        return False
    _prelude(s, K[i], c, ints, fl, W, K[i + 1])
    return True


@njit(cache=True)
def _problem(s, nx, mon_f, mon_i):
    """The divergence checks of :class:`~.monitor.DivergenceMonitor`, packed:
    0 fine, 1 non-finite state, 2 |η_i| above mon_f[0], 3 loop-closure drift above mon_f[1]."""
    for i in range(s.shape[0]):
        if not np.isfinite(s[i]):
            return 1
    for i in range(nx, s.shape[0]):
        if abs(s[i]) > mon_f[0]:
            return 2
    nd, ni = mon_i[0], mon_i[1]
    for r in range(nd):
        acc = s[mon_i[2 + r]] - mon_f[2 + r]
        for k in range(ni):
            acc -= mon_f[2 + nd + r * ni + k] * s[mon_i[2 + nd + k]]
        if abs(acc) > mon_f[1]:
            return 3
    return 0


@njit(cache=True)
def _solve_then_combine(M, hfull, tau, s, K, dt, ints, fl, W, out, mon_f, mon_i):
    """K[3, nx:] = η̇ at the last stage; out = s + dt/6 (k1 + 2 k2 + 2 k3 + k4); then the
    next step's first prelude at ``out`` (so its q, v, Ṡη and K[0, :nx] are ready) and the
    divergence checks of ``out``.  Returns -1 if D̄ is not SPD, else :func:`_problem`'s code."""
    n = s.shape[0]
    nx, nq, nv = ints[_NX], ints[_NQ], ints[_NV]
    if not _eta_dot(M, hfull, tau, W[n : n + nq], ints, fl, W[n + nq + 2 * nv :], K[3, nx:]):
        return -1
    for j in range(n):
        out[j] = s[j] + (dt / 6.0) * (K[0, j] + 2.0 * K[1, j] + 2.0 * K[2, j] + K[3, j])
    _prelude(out, out, 0.0, ints, fl, W, K[0])  # y = out + 0·out = out
    return _problem(out, nx, mon_f, mon_i)


class FastZOHStep:
    """``step(s, tau) -> s_next``: one RK4 step of the robot's own dynamics, τ held."""

    def __init__(self, robot, dt: float):
        fast = robot.dynamics.fast
        if fast is None:
            raise MmdynError("this robot's reduction has no compiled form; use simulation.step.ZOHStep")
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"the step dt must be a positive number of seconds, got {dt!r}")
        coords = TreeCoordinates(robot)
        self.robot, self.fast, self.dt = robot, fast, float(dt)
        self.model, self.data = robot.model, robot.model.createData()
        self.nx = coords.nx
        self.layout = Layout(robot.model, fast.S0, fast.rot, fast.B,
                             tree=(coords._iq1, coords._jx1, coords._iq2, coords._jx2))  # fmt: skip
        n, nq, nv = self.nx + robot.n_eta, robot.nq, robot.nv
        self._work = np.zeros(n + nq + 2 * nv + self.layout.work.shape[0])  # [y | q | v | a | solver]
        self._y = self._work[:n]
        self._q = self._work[n : n + nq]
        self._v = self._work[n + nq : n + nq + nv]
        self._a = self._work[n + nq + nv : n + nq + 2 * nv]
        self._K = np.zeros((4, n))  # the RK4 stage rates k1..k4
        self._zero = np.zeros(n)
        self.watch(None)
        self._last = None  # the last state returned; work/k1 then hold its first prelude

    def q_of(self, s: np.ndarray) -> np.ndarray:
        """The configuration of state ``s``, computed exactly as the RK4 stages do."""
        if s is self._last:
            return self._q.copy()  # prepared by the last step's final kernel
        q = np.empty(self.robot.nq)
        _to_q(s, self.layout.ints, q)
        return q

    def watch(self, monitor) -> None:
        """Check every new state as :class:`~.monitor.DivergenceMonitor` ``monitor`` does
        (finite, bounded η, loop closure), inside the last kernel; ``self.problem`` is then
        its code (0: fine) and the monitor explains a non-zero one.  None: finiteness only."""
        if monitor is None:
            self._mon_f, self._mon_i = np.array([np.inf, np.inf]), np.zeros(2, dtype=np.int64)
        else:
            dep, ind, G, c = monitor._fast_args
            self._mon_f = np.concatenate([[monitor.max_speed, monitor.drift_tol], c, np.ravel(G)])
            self._mon_i = np.concatenate([[len(dep), len(ind)], dep, ind]).astype(np.int64)
        self.problem = 0
        # everything advance() reads, in one tuple (a single unpacking in the hot path)
        self._hot = (self._K, 0.5 * self.dt, self.dt, self.model, self.data, self.layout.ints, self.layout.fl,
                     self._work, self._q, self._v, self._a, self._mon_f, self._mon_i)  # fmt: skip

    def prime(self, s: np.ndarray) -> None:
        """Prepare the first stage at ``s`` (its q, v, Ṡη in ``self._q/_v/_a``)."""
        if s is not self._last:
            _prelude(s, self._zero, 0.0, self.layout.ints, self.layout.fl, self._work, self._K[0])
            self._last = s

    def __call__(self, s: np.ndarray, tau: np.ndarray) -> np.ndarray:
        self.prime(s)
        q, fast = self._q, self.fast
        if fast._key == (q.tobytes(), s[self.nx :].tobytes()):
            M, hfull = fast._M, fast._hfull  # the controller's evaluation at this very state
        else:
            M = pin.crba(self.model, self.data, q)
            hfull = pin.rnea(self.model, self.data, q, self._v, self._a)
        return self.advance(s, np.asarray(tau, dtype=float), M, hfull)

    def advance(self, s: np.ndarray, tau: np.ndarray, M: np.ndarray, hfull: np.ndarray) -> np.ndarray:
        """The RK4 step from a primed ``s`` whose first-stage ``crba``/``rnea`` are ``M``, ``hfull``."""
        K, half, dt, model, data, ints, fl, W, q, v, a, mon_f, mon_i = self._hot
        crba, rnea = pin.crba, pin.rnea
        ok = _solve_then_prelude(M, hfull, tau, s, K, 0, half, ints, fl, W)
        ok = _solve_then_prelude(crba(model, data, q), rnea(model, data, q, v, a), tau, s, K, 1, half, ints, fl, W) and ok
        ok = _solve_then_prelude(crba(model, data, q), rnea(model, data, q, v, a), tau, s, K, 2, dt, ints, fl, W) and ok
        out = np.empty_like(s)
        code = _solve_then_combine(crba(model, data, q), rnea(model, data, q, v, a), tau, s, K, dt, ints, fl, W, out,
                                   mon_f, mon_i)  # fmt: skip
        self.problem = code if code > 0 else 0
        if not ok or code < 0:
            self._last = None
            raise MmdynError("the reduced inertia D̄ stopped being positive definite during the step")
        self._last = out
        return out


def fast_step_for(robot, plant, dt: float):
    """A :class:`FastZOHStep` when the plant is the robot itself and it has a compiled form."""
    if plant is not None and plant is not robot:
        return None
    if getattr(getattr(robot, "dynamics", None), "fast", None) is None:
        return None
    try:
        return FastZOHStep(robot, dt)
    except MmdynError:
        return None

