r"""The compiled closed loop: the common case of :func:`~.runner.simulate`, with less Python.

When the plant is the robot itself, nothing observes or perturbs the run (no observers, no
measurement noise) and the controller has a compiled law whose model is the robot
(:meth:`~mmdyn.control.Controller.compiled`), each step is

* ``crba`` and ``rnea`` at the step's start (the first RK4 stage's, prepared by the previous
  step's last kernel, which also ran the divergence checks),
* one kernel: the law's reduced acceleration, computed torque
  ``τ = P₀⁻¹ (D₀ R_b a + h₀)``, saturation, and the recording of the state and torques,
* :meth:`~.fast.FastZOHStep.advance` (three more ``crba``/``rnea`` and their kernels).

It computes exactly what the general loop computes (the same kernels in the same order;
``tests/test_perf.py`` checks ≤ 1e-12); the general loop serves every other case.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..control.diff import _law as _diff_law
from ..control.omni import _law as _omni_law
from ..exceptions import SimulationDivergedError
from ..reduction.fast import _NQ, _NV, _NX, _computed_torque, njit

__all__ = ["run_compiled", "LAWS"]

#: The compiled laws the closed loop knows, by id.  (A compiled function passed as an
#: argument costs several µs per call to dispatch; a static choice by id costs nothing.)
LAWS = (_omni_law, _diff_law)


@njit(cache=True)
def _control_and_record(law_id, M, hfull, s, k, R0, R1, R2, pf, pi, lo, hi, ints, fl, W, X, Q, E, U, Uc):
    """Row k: a = law(...), τ_cmd by computed torque, τ = clip(τ_cmd); record s, q, η, τ, τ_cmd."""
    n = s.shape[0]
    nx, nq, nv = ints[_NX], ints[_NQ], ints[_NV]
    q = W[n : n + nq]
    eta = s[nx:]
    acc = np.empty(eta.shape[0])
    if law_id == 0:
        _omni_law(q, eta, R0[k], R1[k], R2[k], pf, pi, acc)
    else:
        _diff_law(q, eta, R0[k], R1[k], R2[k], pf, pi, acc)
    cmd = Uc[k]
    _computed_torque(M, hfull, acc, q, ints, fl, W[n + nq + 2 * nv :], cmd)
    finite = True
    for i in range(cmd.shape[0]):
        U[k, i] = min(max(cmd[i], lo[i]), hi[i])
        if not math.isfinite(cmd[i]):
            finite = False
    for i in range(nx):
        X[k, i] = s[i]
    for i in range(nq):
        Q[k, i] = q[i]
    for i in range(eta.shape[0]):
        E[k, i] = eta[i]
    return finite


def run_compiled(robot, compiled, step, monitor, T, s, X, Q, E, U, Uc, bar, chunk) -> np.ndarray:
    """Run the steps ``0 … n-1`` and record row ``n``; returns the final state (see module doc)."""
    law, (R0, R1, R2), pf, pi, lo, hi = compiled
    law_id = LAWS.index(law)
    model, data = step.model, step.data
    ints, fl, W = step.layout.ints, step.layout.fl, step._work
    n = len(T) - 1
    step.watch(monitor)  # the divergence checks run inside the step's last kernel
    step.prime(s)
    q, v, a = step._q, step._v, step._a
    crba, rnea, advance, record = pin.crba, pin.rnea, step.advance, _control_and_record
    for k in range(n + 1):
        M = crba(model, data, q)
        hfull = rnea(model, data, q, v, a)
        if not record(law_id, M, hfull, s, k, R0, R1, R2, pf, pi, lo, hi, ints, fl, W, X, Q, E, U, Uc):
            bad = [robot.actuator_names[i] for i in np.flatnonzero(~np.isfinite(Uc[k]))]
            raise SimulationDivergedError(
                f"simulation diverged at t = {T[k]:.6g} s (step {k}): the controller returned non-finite torques "
                f"for {bad}", t=float(T[k]), step=k, what="non-finite torque")  # fmt: skip
        if k == n:
            break
        s = advance(s, U[k], M, hfull)
        monitor.check_after(T[k + 1], k + 1, s, step.problem)
        if (k + 1) % chunk == 0:
            bar.update(chunk)
    return s
