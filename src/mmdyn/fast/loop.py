r"""The compiled closed loop: the common case of :func:`~.runner.simulate`, with less Python.

When nothing observes or perturbs the run (no observers, no measurement noise), the plant
has the fast step (:class:`~.fast.FastZOHStep`: the robot, or a copy with other masses and
inertias) and the controller has a compiled law whose model is the plant or another copy
(:meth:`~mmdyn.control.Controller.compiled`, :func:`~.fast.same_structure`: a model error
study), each step is

* ``crba`` and ``rnea`` at the step's start (the first RK4 stage's, prepared by the previous
  step's last kernel, which also ran the divergence checks) — and, when the controller's
  model is not the plant, the same two calls on that model;
* one kernel (:func:`_control_record_stage`, or :func:`_control_record_then_stage` for a
  separate model): the law's reduced acceleration, computed torque
  ``τ = P₀⁻¹ (D₀ R_b a + h₀)`` on the controller's model, saturation, the recording of the
  state and torques, and the first RK4 stage (from the same projection when the models
  are one);
* the three other stages of :class:`~.fast.FastZOHStep` (``crba``, ``rnea`` and a kernel each).

The run is recorded into one array of rows ``[x | η | q | τ | τ_cmd]`` (one argument instead
of five), split into the result's arrays at the end.  It computes exactly what the general
loop computes (the same kernels in the same order; ``tests/test_perf.py`` checks ≤ 1e-12);
the general loop serves every other case.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..control.diff import _law as _diff_law
from ..control.omni import _law as _omni_law
from ..exceptions import MmdynError, SimulationDivergedError
from ..reduction.fast import _M, _NQ, _NU, _NX, _project, _torque_projected, _work_views, kernel
from .fast import _ROW_ACC, _ROW_DT, _combine, _stage, _stage_projected, _views

__all__ = ["run_compiled", "LAWS"]

#: The compiled laws the closed loop knows, by id (``ci[0]``).  (A compiled function passed as an
#: argument costs several µs per call to dispatch; a static choice by id costs nothing.)
LAWS = (_omni_law, _diff_law)


@kernel
def _control_record(M, hfull, k, ints, W, ref, cf, ci, rec, D, h, L, rhs, T):
    """Row k of the run from the controller model's ``crba``/``rnea``; False if the
    commanded torque is not finite.  Leaves that model's projection in ``D``, ``h``.

    ``a = law(q, η, r₀, r₁, r₂)`` — the law ``LAWS[ci[0]]``, ``ref[k] = [r₀ | r₁ | r₂]``
    (widths ``ci[1]``, ``ci[2]``, the rest), parameters ``pf = cf[2 nu:]``, ``pi = ci[3:]`` —
    then ``τ_cmd`` by computed torque, ``τ = clip(τ_cmd, cf[:nu], cf[nu:2 nu])`` and
    ``rec[k] = [s | q | τ | τ_cmd]``.
    """
    s, tau, _, _, q, _, _, fl, _ = _views(ints, W)
    n, nq, nu, m = s.shape[0], ints[_NQ], ints[_NU], ints[_M]
    eta = s[ints[_NX] :]
    w0, w1 = ci[1], ci[1] + ci[2]
    r = ref[k]
    acc = W[_ROW_ACC, :m]
    if ci[0] == 0:
        _omni_law(q, eta, r[:w0], r[w0:w1], r[w1:], cf[2 * nu :], ci[3:], acc)
    else:
        _diff_law(q, eta, r[:w0], r[w0:w1], r[w1:], cf[2 * nu :], ci[3:], acc)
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
def _control_record_stage(M, hfull, k, ints, W, ref, cf, ci, rec):
    """:func:`_control_record` with the plant as the controller's model, then the first RK4
    stage from the same projection.  Returns 0, 1 (non-finite torque) or 2 (D̄ not positive
    definite)."""
    _, _, K, _, _, _, _, _, w = _views(ints, W)
    D, h, L, rhs, T = _work_views(ints, w)
    if not _control_record(M, hfull, k, ints, W, ref, cf, ci, rec, D, h, L, rhs, T):
        return 1
    if not _stage_projected(K[0], W[_ROW_DT, 0], K[1], ints, W, D, h, L, rhs):
        return 2
    return 0


@kernel
def _control_record_then_stage(Mc, hc, M, hfull, k, ints, W, ref, cf, ci, rec):
    """:func:`_control_record` on a controller model of the plant's structure (``Mc``,
    ``hc``: its ``crba``/``rnea`` at the same q, v, Ṡη), then the plant's first RK4 stage
    (``M``, ``hfull``).  Returns as :func:`_control_record_stage`."""
    _, _, K, _, _, _, _, fl, w = _views(ints, W)
    D, h, L, rhs, T = _work_views(ints, w)
    if not _control_record(Mc, hc, k, ints, W, ref, cf, ci, rec, D, h, L, rhs, T):
        return 1
    _project(M, hfull, ints, fl, D, h, T)
    if not _stage_projected(K[0], W[_ROW_DT, 0], K[1], ints, W, D, h, L, rhs):
        return 2
    return 0


def run_compiled(robot, compiled, step, monitor, T, s, X, Q, E, U, Uc, bar, chunk) -> np.ndarray:
    """Run the steps ``0 … n-1`` from ``s`` and fill rows ``0 … n`` of X, Q, E, U, Uc;
    returns the final state (see the module doc)."""
    law, tables, pf, pi, lo, hi, cmodel = compiled
    model, data, ints = step.model, step.data, step.layout.ints
    # the controller's own crba/rnea when its model is not the plant (same structure: checked by the runner)
    cm = None if cmodel is step.robot else cmodel.model
    cd = None if cm is None else cm.createData()
    n, nx, nq, nu = len(T) - 1, X.shape[1], Q.shape[1], U.shape[1]
    ns = nx + E.shape[1]
    ref = np.ascontiguousarray(np.hstack(tables))
    cf = np.concatenate([lo, hi, pf]).astype(float)
    ci = np.concatenate([[LAWS.index(law), tables[0].shape[1], tables[1].shape[1]], pi]).astype(np.int64)
    rec = np.empty((n + 1, ns + nq + 2 * nu))
    step.watch(monitor)  # the divergence checks run inside the step's last kernel
    step.prime(s)
    W, state, q, v, a = step.work, step.state, step._q, step._v, step._a
    crba, rnea, first, first2 = pin.crba, pin.rnea, _control_record_stage, _control_record_then_stage
    stage, combine = _stage, _combine
    every = monitor.closure_every if monitor.has_closures else n + 1  # the Python-side checks
    for k in range(n + 1):
        if cm is None:
            code = first(crba(model, data, q), rnea(model, data, q, v, a), k, ints, W, ref, cf, ci, rec)
        else:
            code = first2(crba(cm, cd, q), rnea(cm, cd, q, v, a), crba(model, data, q), rnea(model, data, q, v, a), k,
                          ints, W, ref, cf, ci, rec)  # fmt: skip
        if code == 1:
            bad = [robot.actuator_names[i] for i in np.flatnonzero(~np.isfinite(rec[k, ns + nq + nu :]))]
            raise SimulationDivergedError(
                f"simulation diverged at t = {T[k]:.6g} s (step {k}): the controller returned non-finite torques "
                f"for {bad}", t=float(T[k]), step=k, what="non-finite torque")  # fmt: skip
        if k == n:
            break
        if code or not stage(crba(model, data, q), rnea(model, data, q, v, a), 1, ints, W) \
                or not stage(crba(model, data, q), rnea(model, data, q, v, a), 2, ints, W):  # fmt: skip
            code = -1
        else:
            code = combine(crba(model, data, q), rnea(model, data, q, v, a), ints, W)
        if code < 0:
            step._last = None
            from .failure import step_failure  # why: the torque, the velocities or the plant's D̄

            err = step_failure(robot, step.robot, monitor.coords, state.copy(), rec[k, ns + nq : ns + nq + nu].copy(),
                               step.dt, float(T[k]), k)
            raise err or MmdynError(f"the reduced inertia D̄ stopped being positive definite during step {k} "
                                    f"(t = {T[k]:.6g} s)")  # fmt: skip
        if code or (k + 1) % every == 0:
            monitor.check_after(T[k + 1], k + 1, state, code)
        if (k + 1) % chunk == 0:
            bar.update(chunk)
    step._last = None  # the work buffer's state is not an array the caller holds
    X[:], E[:], Q[:] = rec[:, :nx], rec[:, nx:ns], rec[:, ns : ns + nq]
    U[:], Uc[:] = rec[:, ns + nq : ns + nq + nu], rec[:, ns + nq + nu :]
    return state.copy()
