r"""How fast the passive joint forces act, and the RK4 step they allow.

A description's ``<dynamics damping friction>`` (and a passive suspension's springs) act
through the reduced inertia: linearized at a state, the passive part of the dynamics is

.. math::

    \bar D\,\ddot\xi + \bar D_d\,\dot\xi + \bar K\,\xi = 0, \qquad
    \bar D_d = S^T \operatorname{diag}(c_i)\,S, \quad \bar K = S^T \operatorname{diag}(k_i)\,S,

with ``c_i = d_i + f_i (1 − tanh²(q̇_i/ε))/ε`` the slope of the joint's damping and smoothed
Coulomb friction ``−d q̇ − f tanh(q̇/ε)`` at its velocity.  Its eigenvalues λ are the rates
the integrator must follow.  A link with little inertia behind a large damping is stiff:
Fetch's wrist roll (``d = 5`` N·m·s/rad on 5e-3 kg·m²) decays at about 4000 /s, and the
classical RK4 step is stable on the negative real axis only for ``|λ| dt ≤``
:data:`RK4_REAL_LIMIT` (2.785): at 1 ms it diverges.  The Coulomb slope is steep where a
joint's velocity crosses zero (youBot's arm: ``f = 0.5`` N·m, ε = 0.01 rad/s, 10⁴ /s; at 1 ms
the arm chatters by tenths of a radian) and flat where it keeps moving (a base's wheels on a
circle), so the rate is taken at the velocities the run meets (``velocities=``: samples of
the reference), else at rest.  :func:`stable_step` divides a step by the smallest integer
that brings ``|λ|max dt`` under :data:`STEP_MARGIN` times that limit (``mmdyn track`` uses it
when ``--dt`` is not given).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["RK4_REAL_LIMIT", "STEP_MARGIN", "passive_rate", "stable_step"]

#: the classical RK4 step's stability interval on the negative real axis: |λ dt| ≤ 2.785
RK4_REAL_LIMIT = 2.785
#: the fraction of that limit :func:`stable_step` keeps |λ|max dt under
STEP_MARGIN = 0.8


def passive_rate(robot: Any, q: np.ndarray | None = None, velocities: np.ndarray | None = None) -> tuple[float, str]:
    """The largest |λ| (1/s) of the passive forces' linearized dynamics, and the reduced
    velocity (η name) its mode moves most; ``(0.0, "")`` for a robot without passive forces.

    D̄ is taken at ``q`` (default: the neutral configuration); each joint's slope ``c_i`` is
    its largest over the rows of ``velocities`` (tree velocities v, k × nv), else at rest."""
    dyn = getattr(robot, "dynamics", None)
    passive = getattr(dyn, "passive", None)
    if passive is None or not len(passive):
        return 0.0, ""
    q = robot.neutral() if q is None else np.asarray(q, dtype=float)
    n = int(robot.n_eta)
    S = np.asarray(robot.S(q))
    D = np.asarray(robot.reduced(q, np.zeros(n), coriolis_matrix=False).D)
    d_tree = np.zeros(robot.nv)
    k_tree = np.zeros(robot.nv)
    rows = np.zeros((1, robot.nv)) if velocities is None else np.atleast_2d(np.asarray(velocities, dtype=float))
    d_tree[passive.vi] = np.max([passive.damping(v) for v in rows], axis=0)
    k_tree[passive.vi] = passive.k
    Dd = S.T @ (d_tree[:, None] * S)
    K = S.T @ (k_tree[:, None] * S)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.linalg.solve(D, K)
    A[n:, n:] = -np.linalg.solve(D, Dd)
    w, V = np.linalg.eig(A)
    if not np.all(np.isfinite(w)):
        return math.inf, ""
    k = int(np.argmax(np.abs(w)))
    mode = np.abs(V[:n, k]) + np.abs(V[n:, k])
    names = list(robot.eta_names)
    return float(abs(w[k])), str(names[int(np.argmax(mode))]) if names else ""


def stable_step(
    robot: Any, dt: float, q: np.ndarray | None = None, velocities: np.ndarray | None = None
) -> tuple[float, float, str]:
    """``(step, rate, eta_name)``: ``dt`` divided by the smallest integer k ≥ 1 with
    ``rate · dt / k ≤ STEP_MARGIN · RK4_REAL_LIMIT`` (:func:`passive_rate` at ``q`` and
    ``velocities``), the rate and the reduced velocity of its mode.  ``step == dt`` when the
    passive forces are slow enough."""
    rate, name = passive_rate(robot, q, velocities)
    bound = STEP_MARGIN * RK4_REAL_LIMIT
    if not math.isfinite(rate) or rate * dt <= bound:
        return float(dt), rate, name
    k = math.ceil(rate * dt / bound)
    return float(dt) / k, rate, name
