r"""The compiled closed loop: the common case of :func:`~.runner.simulate`, with less Python.

When nothing observes or perturbs the run (no observers, no measurement noise), the plant
has the compiled step (:class:`~.step.FastZOHStep`: the robot, or a copy with other masses and
inertias) and the controller has a compiled law (:data:`~.laws.LAWS`) whose model is the plant
or another copy (:meth:`mmdyn.control.Controller.compiled`, :meth:`~.reduced.Compiled.same_structure`:
a model error study), each step is

* ``crba`` and ``rnea`` at the step's start (the first RK4 stage's, prepared by the previous
  step's last kernel, which also ran the divergence checks) — and, when the controller's
  model is not the plant, the same two calls on that model;
* one kernel (:func:`_control_record_stage`, or :func:`_control_record_then_stage` for a
  separate model): the law's reduced acceleration, computed torque
  ``τ = P₀⁻¹ (D₀ R_b a + h₀)`` on the controller's model, saturation, the recording of the
  state and torques, and the first RK4 stage (from the same projection when the models
  are one);
* the three other stages of :class:`~.step.FastZOHStep` (``crba``, ``rnea`` and a kernel each).

The run is recorded into one array of rows ``[x | η | q | τ | τ_cmd]`` (one argument instead
of five), split into the result's arrays at the end.  It computes exactly what the general
loop computes (the same kernels in the same order; ``tests/test_perf.py`` checks ≤ 1e-12);
the general loop serves every other case.

:func:`closed_loop` is the one place that decides whether a run takes this loop: it returns
a :class:`ClosedLoop` or None.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import MmdynError, SimulationDivergedError
from .kernel import entry, kernel
from .laws import LAWS, apply_law
from .layout import Head, Row, _solver_views, _step_views
from .reduced import Compiled, _project, _torque_projected
from .step import FastZOHStep, _combine, _stage, _stage_projected, compiled_of

__all__ = ["ClosedLoop", "closed_loop"]


@kernel
def _control_record(
    M: np.ndarray,
    hfull: np.ndarray,
    k: int,
    ints: np.ndarray,
    W: np.ndarray,
    ref: np.ndarray,
    cf: np.ndarray,
    ci: np.ndarray,
    rec: np.ndarray,
    D: np.ndarray,
    h: np.ndarray,
    L: np.ndarray,
    rhs: np.ndarray,
    T: np.ndarray,
) -> bool:
    """Row k of the run from the controller model's ``crba``/``rnea``; False if the
    commanded torque is not finite.  Leaves that model's projection in ``D``, ``h``.

    ``a = law(q, η, r₀, r₁, r₂)`` — the law ``LAWS[ci[0]]`` (:func:`~.laws.apply_law`), ``ref[k] = [r₀ | r₁ | r₂]``
    (widths ``ci[1]``, ``ci[2]``, the rest), parameters ``pf = cf[2 nu:]``, ``pi = ci[3:]`` —
    then ``τ_cmd`` by computed torque, ``τ = clip(τ_cmd, cf[:nu], cf[nu:2 nu])`` and
    ``rec[k] = [s | q | τ | τ_cmd]``.
    """
    s, tau, _, _, q, _, _, fl, _ = _step_views(ints, W)
    n, nq, nu, m = s.shape[0], ints[Head.NQ], ints[Head.NU], ints[Head.M]
    eta = s[ints[Head.NX] :]
    w0, w1 = ci[1], ci[1] + ci[2]
    r = ref[k]
    acc = W[Row.ACC, :m]
    apply_law(ci[0], q, eta, r[:w0], r[w0:w1], r[w1:], cf[2 * nu :], ci[3:], acc)
    row = rec[k]
    cmd = row[n + nq + nu :]
    _project(M, hfull, ints, fl, D, h, T)
    _torque_projected(acc, q, ints, fl, D, h, L, rhs, cmd)
    finite = True
    for i in range(nu):
        tau[i] = min(max(cmd[i], cf[i]), cf[nu + i])
        row[n + nq + i] = tau[i]
        if not math.isfinite(cmd[i]):
            finite = False
    for i in range(n):
        row[i] = s[i]
    for i in range(nq):
        row[n + i] = q[i]
    return finite


@kernel
def _control_record_stage(
    M: np.ndarray,
    hfull: np.ndarray,
    k: int,
    ints: np.ndarray,
    W: np.ndarray,
    ref: np.ndarray,
    cf: np.ndarray,
    ci: np.ndarray,
    rec: np.ndarray,
) -> int:
    """:func:`_control_record` with the plant as the controller's model, then the first RK4
    stage from the same projection.  Returns 0, 1 (non-finite torque) or 2 (D̄ not positive
    definite)."""
    _, _, K, _, _, _, _, _, w = _step_views(ints, W)
    D, h, L, rhs, T = _solver_views(ints, w)
    if not _control_record(M, hfull, k, ints, W, ref, cf, ci, rec, D, h, L, rhs, T):
        return 1
    if not _stage_projected(K[0], W[Row.DT, 0], K[1], ints, W, D, h, L, rhs):
        return 2
    return 0


@kernel
def _control_record_then_stage(
    Mc: np.ndarray,
    hc: np.ndarray,
    M: np.ndarray,
    hfull: np.ndarray,
    k: int,
    ints: np.ndarray,
    W: np.ndarray,
    ref: np.ndarray,
    cf: np.ndarray,
    ci: np.ndarray,
    rec: np.ndarray,
) -> int:
    """:func:`_control_record` on a controller model of the plant's structure (``Mc``,
    ``hc``: its ``crba``/``rnea`` at the same q, v, Ṡη), then the plant's first RK4 stage
    (``M``, ``hfull``).  Returns as :func:`_control_record_stage`."""
    _, _, K, _, _, _, _, fl, w = _step_views(ints, W)
    D, h, L, rhs, T = _solver_views(ints, w)
    if not _control_record(Mc, hc, k, ints, W, ref, cf, ci, rec, D, h, L, rhs, T):
        return 1
    _project(M, hfull, ints, fl, D, h, T)
    if not _stage_projected(K[0], W[Row.DT, 0], K[1], ints, W, D, h, L, rhs):
        return 2
    return 0


def closed_loop(step: Any, law: tuple[Any, ...] | None) -> ClosedLoop | None:
    """The compiled closed loop of ``step`` under a controller's compiled law, or None.

    ``law``: what :meth:`mmdyn.control.Controller.compiled` returns — ``(kernel, reference
    tables, pf, pi, lo, hi, model)`` — or None.  The loop applies when ``step`` is the compiled
    step, the kernel is one of :data:`~.laws.LAWS`, and the controller's model has compiled
    dynamics with an input map of full row rank (computed torque in a kernel; P₀⁺ when wide) and the
    plant's structure (the plant itself or a copy with other inertias).  The one place that
    decides; the caller checks ``is None``.
    """
    if law is None or not isinstance(step, FastZOHStep):
        return None
    kern, tables, pf, pi, lo, hi, model = law
    cmodel = compiled_of(model)
    if not any(kern is k for k in LAWS) or cmodel is None or not cmodel.right_inverse:
        return None
    if not step.fast.same_structure(cmodel):
        return None
    return ClosedLoop(step, LAWS.index(kern), tables, pf, pi, lo, hi, None if model is step.robot else cmodel)


class ClosedLoop:
    """One run of the compiled closed loop (built by :func:`closed_loop`)."""

    def __init__(
        self,
        step: FastZOHStep,
        which: int,
        tables: Sequence[np.ndarray],
        pf: np.ndarray,
        pi: np.ndarray,
        lo: np.ndarray,
        hi: np.ndarray,
        cmodel: Compiled | None,
    ) -> None:
        self.step = step
        self.which, self.tables, self.lo, self.hi = which, tables, lo, hi
        self.pf, self.pi = pf, pi
        self.cmodel = cmodel  # the controller's own model when it is not the plant (same structure)

    def run(
        self,
        monitor: Any,
        T: np.ndarray,
        s: np.ndarray,
        on_failure: Callable[..., Exception | None],
        progress: Callable[[int], object],
        chunk: int,
        actuator_names: Sequence[str],
    ) -> tuple[np.ndarray, np.ndarray]:
        """Run the steps ``0 … n-1`` from ``s``; returns ``(rec, final state)`` with the rows
        ``rec[k] = [x | η | q | τ | τ_cmd]`` for ``k = 0 … n``.

        ``monitor``: the divergence monitor (``packed`` checks, ``closure_every``,
        ``has_closures``, ``check_after``); ``on_failure(state, tau, k)``: the error for a step
        that failed (or None: "D̄ stopped being positive definite"); ``progress(chunk)`` every
        ``chunk`` steps.
        """
        step = self.step
        model, data, ints = step.model, step.data, step.layout.ints
        cm = None if self.cmodel is None else self.cmodel.model
        cd = None if cm is None else cm.createData()
        n, nq, nu = len(T) - 1, step.robot.nq, len(self.lo)
        ns = s.shape[0]
        ref = np.ascontiguousarray(np.hstack(self.tables))
        cf = np.concatenate([self.lo, self.hi, self.pf]).astype(float)
        ci = np.concatenate([[self.which, self.tables[0].shape[1], self.tables[1].shape[1]], self.pi]).astype(np.int64)
        rec = np.empty((n + 1, ns + nq + 2 * nu))
        step.watch(monitor)  # the divergence checks run inside the step's last kernel
        step.prime(s)
        W, state, q, v, a = step.work, step.state, step._q, step._v, step._a
        crba, rnea = pin.crba, pin.rnea
        # the kernels' entry points for this run's argument types (no per-call type dispatch)
        M0, h0 = crba(model, data, q), rnea(model, data, q, v, a)  # (their types, not values, matter)
        first = entry(_control_record_stage, M0, h0, 0, ints, W, ref, cf, ci, rec)
        first2 = _control_record_then_stage
        if cm is not None:
            first2 = entry(_control_record_then_stage, crba(cm, cd, q), rnea(cm, cd, q, v, a), M0, h0, 0, ints, W, ref,
                           cf, ci, rec)  # fmt: skip
        stage, combine = entry(_stage, M0, h0, 1, ints, W), entry(_combine, M0, h0, ints, W)
        every = monitor.closure_every if monitor.has_closures else n + 1  # the Python-side checks
        for k in range(n + 1):
            if cm is None:
                code = first(crba(model, data, q), rnea(model, data, q, v, a), k, ints, W, ref, cf, ci, rec)
            else:
                code = first2(crba(cm, cd, q), rnea(cm, cd, q, v, a), crba(model, data, q), rnea(model, data, q, v, a),
                              k, ints, W, ref, cf, ci, rec)  # fmt: skip
            if code == 1:
                bad = [actuator_names[int(i)] for i in np.flatnonzero(~np.isfinite(rec[k, ns + nq + nu :]))]
                raise SimulationDivergedError(
                    f"simulation diverged at t = {T[k]:.6g} s (step {k}): the controller returned non-finite "
                    f"torques for {bad}", t=float(T[k]), step=k, what="non-finite torque")  # fmt: skip
            if k == n:
                break
            if code or not stage(crba(model, data, q), rnea(model, data, q, v, a), 1, ints, W) \
                    or not stage(crba(model, data, q), rnea(model, data, q, v, a), 2, ints, W):  # fmt: skip
                code = -1
            else:
                code = combine(crba(model, data, q), rnea(model, data, q, v, a), ints, W)
            if code < 0:
                step._last = None
                err = on_failure(state.copy(), rec[k, ns + nq : ns + nq + nu].copy(), k)
                raise err or MmdynError(f"the reduced inertia D̄ stopped being positive definite during step {k} "
                                        f"(t = {T[k]:.6g} s)")  # fmt: skip
            if code or (k + 1) % every == 0:
                monitor.check_after(T[k + 1], k + 1, state, code)
            if (k + 1) % chunk == 0:
                progress(chunk)
        step._last = None  # the work buffer's state is not an array the caller holds
        return rec, state.copy()
