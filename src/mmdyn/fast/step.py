r"""The fast simulation step: RK4 with zero-order hold, fused around Pinocchio's calls.

Same physics as :class:`mmdyn.simulation.ZOHStep` over :class:`mmdyn.simulation.StateRate` with the robot as
its own plant — ``ẋ = W(θ) S(q) η``, ``η̇ = D̄⁻¹(Pτ - C̄η - Ḡ)`` from
:mod:`.reduced` — but each RK4 stage is three calls:

``pinocchio.crba``, ``pinocchio.rnea(q, v, Ṡη)`` and one compiled kernel (:func:`_stage`)
that solves the stage's ``η̇`` (projection + Cholesky) and prepares the next stage: its
state ``y = s + c·k``, configuration ``q = to_q(y)``, tree velocity ``v = S(q) η``, ``Ṡη``
and ``ẋ = W(θ) v``.  The last kernel (:func:`_combine`) combines the four stages into the
new state, prepares the next step's first stage and runs the divergence checks.

Everything the kernels read and write lives in **one 2-D work buffer**, a row each (a
compiled call costs about 50 ns per array argument, a reshape inside it more): the state
``s``, the held ``τ``, the stage rates ``k₁…k₄``, the stage's ``y``, ``q``, ``v``, ``Ṡη``, the
constants ``[dt/2, dt]``, the packed divergence checks, the layout's floats, a control
law's acceleration, then the solver's rows (:class:`~.layout.Row`, :func:`~.layout._step_views`).
Pinocchio reads ``q``, ``v``, ``Ṡη`` from their rows in place.  A stage kernel takes ``(M, rnea, i, ints, W)``.

The first stage is at the step's start state, where the controller has just evaluated
the same ``crba``/``rnea`` (computed torque): that evaluation is shared through the
memo of :class:`~.reduced.Compiled`, provided the controller was given
``q = step.q_of(s)`` (the runner does this).  Results equal the reference path
(:class:`mmdyn.simulation.ZOHStep`) to rounding; tests check ≤ 1e-12.

:func:`step_for` is the one place that decides whether a run gets this step.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import DimensionError, MmdynError, SimulationSetupError
from .checks import NO_CHECKS, problem
from .kernel import kernel
from .layout import Head, Row, _offsets, _solver_views, _step_views, step_shape
from .reduced import Compiled, _project, _solve_projected, _velocities

__all__ = ["FastZOHStep", "as_step", "compiled_of", "same_structure", "step_for"]


@kernel
def _to_q(y: np.ndarray, ints: np.ndarray, q: np.ndarray) -> None:
    """q = to_q(y[:nx]) (the numba twin of TreeCoordinates.to_q)."""
    o_iq1, o_jx1, o_iq2, o_jx2 = _offsets(ints)[:4]
    q[0] = y[0]
    q[1] = y[1]
    q[2] = np.cos(y[2])
    q[3] = np.sin(y[2])
    for m in range(ints[Head.N1]):
        q[ints[o_iq1 + m]] = y[ints[o_jx1 + m]]
    for m in range(ints[Head.N2]):
        th = y[ints[o_jx2 + m]]
        q[ints[o_iq2 + m]] = np.cos(th)
        q[ints[o_iq2 + m] + 1] = np.sin(th)


@kernel
def _prelude(
    s: np.ndarray,
    k_in: np.ndarray,
    c: float,
    k_out: np.ndarray,
    y: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    ints: np.ndarray,
    fl: np.ndarray,
) -> None:
    """The stage at ``y = s + c k_in`` (y = s when c = 0): its q = to_q(y), v = S η, a = Ṡη,
    and ``k_out[:nx] = W(θ) v`` (``k_in``, ``k_out``: rows of K)."""
    nx, n = ints[Head.NX], s.shape[0]
    if c == 0.0:
        for r in range(n):
            y[r] = s[r]
    else:
        for r in range(n):
            y[r] = s[r] + c * k_in[r]
    _to_q(y, ints, q)
    _velocities(y[nx:], q, ints, fl, v, a)
    for r in range(nx):
        k_out[r] = v[r]
    k_out[0] = q[2] * v[0] - q[3] * v[1]
    k_out[1] = q[3] * v[0] + q[2] * v[1]


@kernel
def _prime(s_in: np.ndarray, ints: np.ndarray, W: np.ndarray) -> None:
    """s = s_in and the first stage's prelude at it."""
    s, _, K, y, q, v, a, fl, _ = _step_views(ints, W)
    s[:] = s_in
    _prelude(s, K[0], 0.0, K[0], y, q, v, a, ints, fl)


@kernel
def _stage_projected(
    k_i: np.ndarray,
    c: float,
    k_next: np.ndarray,
    ints: np.ndarray,
    W: np.ndarray,
    D: np.ndarray,
    h: np.ndarray,
    L: np.ndarray,
    rhs: np.ndarray,
) -> bool:
    """``k_i[nx:]`` = η̇ of the stage from its projection ``D``, ``h`` (:func:`_project`); then
    the prelude of the next stage at ``y = s + c k_i`` into ``k_next``.  False if D̄ is not
    positive definite.  (Rows instead of a stage index: a constant index would make numba
    compile one version per value.)"""
    s, tau, _, y, q, v, a, fl, _ = _step_views(ints, W)
    nx = ints[Head.NX]
    if not _solve_projected(tau, q, ints, fl, D, h, L, rhs, k_i[nx : nx + ints[Head.M]]):
        return False
    _prelude(s, k_i, c, k_next, y, q, v, a, ints, fl)
    return True


@kernel
def _stage(M: np.ndarray, hfull: np.ndarray, i: int, ints: np.ndarray, W: np.ndarray) -> bool:
    """:func:`_stage_projected` for stage i (0, 1, 2: c = dt/2, dt/2, dt) from its
    ``crba``/``rnea``."""
    D, h, L, rhs, T = _solver_views(ints, W[Row.SOLVER :])
    _project(M, hfull, ints, W[Row.FL], D, h, T)
    K = W[Row.K : Row.K + 4]
    return _stage_projected(K[i], W[Row.DT, 1 if i == 2 else 0], K[i + 1], ints, W, D, h, L, rhs)


@kernel
def _combine(M: np.ndarray, hfull: np.ndarray, ints: np.ndarray, W: np.ndarray) -> int:
    """K[3, nx:] = η̇ at the last stage; ``s ← s + dt/6 (k₁ + 2k₂ + 2k₃ + k₄)``; then the
    next step's first prelude at the new ``s`` and its divergence checks.  Returns -1 if D̄
    is not positive definite, else :func:`~.monitor._problem`'s code."""
    s, tau, K, y, q, v, a, fl, w = _step_views(ints, W)
    D, h, L, rhs, T = _solver_views(ints, w)
    nx, dt = ints[Head.NX], W[Row.DT, 1]
    _project(M, hfull, ints, fl, D, h, T)
    if not _solve_projected(tau, q, ints, fl, D, h, L, rhs, K[3, nx : nx + ints[Head.M]]):
        return -1
    for j in range(s.shape[0]):
        s[j] += (dt / 6.0) * (K[0, j] + 2.0 * K[1, j] + 2.0 * K[2, j] + K[3, j])
    _prelude(s, K[0], 0.0, K[0], y, q, v, a, ints, fl)
    return problem(s, nx, W[Row.MON])


class FastZOHStep:
    """``step(s, tau) -> s_next``: one RK4 step of the robot's own dynamics, τ held."""

    def __init__(self, robot: Any, dt: float) -> None:
        fast = compiled_of(robot)
        if fast is None:
            raise MmdynError("this robot's reduction has no compiled form; use simulation.step.ZOHStep")
        if not (np.isfinite(dt) and dt > 0):
            raise SimulationSetupError(f"the step dt must be a positive number of seconds, got {dt!r}")
        self.robot, self.fast, self.dt = robot, fast, float(dt)
        self.model, self.data = robot.model, robot.model.createData()
        self.nx = robot.model.nv
        self.layout = fast.step_layout()
        self.work: Any = None  # the 2-D work buffer (built by watch)
        self.watch(None)
        self._last: Any = None  # the last state returned; the work buffer then holds its first prelude

    def _allocate(self, mon: np.ndarray) -> None:
        """(Re)build the work buffer wide enough for the packed checks ``mon``, keeping its content."""
        ints, fl = self.layout.ints, self.layout.fl
        shape = step_shape(ints, fl, self.layout.work.shape, mon.shape[0])
        if self.work is None or self.work.shape[1] < shape[1]:
            old, self.work = self.work, np.zeros(shape)
            if old is not None:
                self.work[:, : old.shape[1]] = old
            self.work[Row.DT, :2] = 0.5 * self.dt, self.dt
            self.work[Row.FL, : fl.shape[0]] = fl
            # persistent views (Pinocchio reads q, v, Ṡη from them in place)
            self._s, self._tau, _, _, self._q, self._v, self._a, _, _ = _step_views(ints, self.work)
        self.work[Row.MON] = 0.0
        self.work[Row.MON, : mon.shape[0]] = mon

    @property
    def state(self) -> np.ndarray:
        """The work buffer's current state ``s`` (a view: the next step overwrites it)."""
        return self._s

    def q_of(self, s: np.ndarray) -> np.ndarray:
        """The configuration of state ``s``, computed exactly as the RK4 stages do."""
        if self._is_last(s):
            return self._q.copy()  # prepared by the last step's final kernel
        q = np.empty(self.robot.nq)
        _to_q(s, self.layout.ints, q)
        return q

    def _is_last(self, s: np.ndarray) -> bool:
        """Whether ``s`` is the state the last step returned, unchanged (the work buffer then
        holds its first prelude): the same array *and* the same values, so a caller that edits
        the returned array in place is stepped from what it holds now."""
        return s is self._last and bool((s == self._s).all())

    def watch(self, monitor: Any) -> None:
        """Check every new state as :class:`mmdyn.simulation.DivergenceMonitor` ``monitor`` does
        (finite, bounded η, loop closure), inside the last kernel; ``self.problem`` is then
        its code (0: fine) and the monitor explains a non-zero one.  None: finiteness only."""
        self._allocate(NO_CHECKS if monitor is None else monitor.packed)
        self.problem = 0

    def prime(self, s: np.ndarray) -> None:
        """Load ``s`` into the work buffer and prepare its first stage (q, v, Ṡη)."""
        if not self._is_last(s):
            s_arr = np.asarray(s, dtype=float)
            if s_arr.shape != self._s.shape:
                raise DimensionError(
                    f"the state must have {self._s.shape[0]} entries (the {self.nx} tree coordinates x, y, θ, "
                    f"joints, then the {self.robot.n_eta} reduced velocities η), got shape {s_arr.shape}")  # fmt: skip
            _prime(s_arr, self.layout.ints, self.work)
            self._last = s

    def __call__(self, s: np.ndarray, tau: np.ndarray) -> np.ndarray:
        self.prime(s)
        q, memo = self._q, self.fast.scratch()  # this thread's last evaluation (a controller's)
        if memo.key == (q.tobytes(), self._s[self.nx :].tobytes()):
            M, hfull = memo.M, memo.hfull  # the controller's evaluation at this very state
        else:
            M = pin.crba(self.model, self.data, q)
            hfull = pin.rnea(self.model, self.data, q, self._v, self._a)
        tau = np.asarray(tau, dtype=float)
        if tau.shape != self._tau.shape:
            raise DimensionError(f"the torque must have {self.robot.nu} entries {list(self.robot.actuator_names)}, "
                             f"got shape {tau.shape}")  # fmt: skip
        self._tau[:] = tau
        return self.advance(M, hfull)

    def advance(self, M: np.ndarray, hfull: np.ndarray) -> np.ndarray:
        """The RK4 step from the loaded state and torque, whose first-stage ``crba``/``rnea``
        are ``M``, ``hfull``; returns the new state (a new array)."""
        model, data, ints, W, q, v, a = self.model, self.data, self.layout.ints, self.work, self._q, self._v, self._a
        crba, rnea = pin.crba, pin.rnea
        self._last = None
        ok = _stage(M, hfull, 0, ints, W)
        ok = ok and _stage(crba(model, data, q), rnea(model, data, q, v, a), 1, ints, W)
        ok = ok and _stage(crba(model, data, q), rnea(model, data, q, v, a), 2, ints, W)
        code = _combine(crba(model, data, q), rnea(model, data, q, v, a), ints, W) if ok else -1
        if code < 0:
            raise MmdynError("the reduced inertia D̄ stopped being positive definite during the step")
        self.problem = code
        out = self._s.copy()
        self._last = out
        return out


def compiled_of(model: Any) -> Compiled | None:
    """The compiled reduced dynamics of ``model`` — a robot's ``compiled`` (see
    :func:`mmdyn.fast.compile`) — or None (a robot without one, a paper's printed model, any
    other object with ``eta_dot``/``reduced``)."""
    fast = getattr(model, "compiled", None)
    return fast if isinstance(fast, Compiled) else None


def same_structure(a: Any, b: Any) -> bool:
    """Whether robots ``a`` and ``b`` differ at most in masses and inertias (same joints,
    wheels, velocity map and actuators): then one's compiled step and kernels serve the other."""
    if a is b:
        return True
    ca = compiled_of(a)
    return ca is not None and ca.same_structure(compiled_of(b))


def step_for(robot: Any, plant: Any, dt: float) -> FastZOHStep | None:
    """The compiled step of the plant (default: the robot) when it has a compiled form with
    tree coordinates and, if it is another robot, the same structure as ``robot``
    (:func:`same_structure`: a perturbed copy); else None (then the caller's plain step)."""
    target = robot if plant is None else plant
    fast = compiled_of(target)
    if fast is None or fast.tree is None:
        return None
    if target is not robot and not fast.same_structure(compiled_of(robot)):
        return None
    return FastZOHStep(target, dt)


def as_step(step: Any) -> FastZOHStep | None:
    """``step`` if it is the compiled step (it runs the divergence checks itself), else None."""
    return step if isinstance(step, FastZOHStep) else None
