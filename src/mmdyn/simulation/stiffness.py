r"""How fast the passive joint forces act, and the RK4 step they allow.

A description's ``<dynamics damping friction>`` (and a passive suspension's springs) act
through the reduced inertia: linearized about rest, the passive part of the dynamics is

.. math::

    \bar D\,\ddot\xi + \bar D_d\,\dot\xi + \bar K\,\xi = 0, \qquad
    \bar D_d = S^T \operatorname{diag}(d_i)\,S, \quad \bar K = S^T \operatorname{diag}(k_i)\,S.

Its eigenvalues λ are the rates the integrator must follow.  The smoothed Coulomb friction
``f tanh(q̇/ε)`` is left out: its force is bounded by ``f``, so however steep its slope at
rest (``f/ε``) it cannot make the step diverge (Stretch's wheels: ``f = 10.5`` N·m would
count as 10⁵ /s, and 1 ms tracks it).  A link with little inertia behind
a large damping is stiff: Fetch's wrist roll (``d = 5`` N·m·s/rad on 0.005 kg·m²) decays at
about 4000 /s, and the classical RK4 step is stable on the negative real axis only for
``|λ| dt ≤`` :data:`RK4_REAL_LIMIT` (2.785): at 1 ms it diverges.
:func:`stable_step` divides a step by the smallest integer that brings ``|λ|max dt`` under
:data:`STEP_MARGIN` times that limit (``mmdyn track`` uses it when ``--dt`` is not given).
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


def passive_rate(robot: Any, q: np.ndarray | None = None) -> tuple[float, str]:
    """The largest |λ| (1/s) of the passive forces' linearized dynamics at ``q`` (default:
    the neutral configuration) at rest, and the reduced velocity (η name) its mode moves most;
    ``(0.0, "")`` for a robot without passive forces."""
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
    d_tree[passive.vi] = passive.d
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


def stable_step(robot: Any, dt: float, q: np.ndarray | None = None) -> tuple[float, float, str]:
    """``(step, rate, eta_name)``: ``dt`` divided by the smallest integer k ≥ 1 with
    ``rate · dt / k ≤ STEP_MARGIN · RK4_REAL_LIMIT`` (:func:`passive_rate`), the rate and the
    reduced velocity of its mode.  ``step == dt`` when the passive forces are slow enough."""
    rate, name = passive_rate(robot, q)
    bound = STEP_MARGIN * RK4_REAL_LIMIT
    if not math.isfinite(rate) or rate * dt <= bound:
        return float(dt), rate, name
    k = math.ceil(rate * dt / bound)
    return float(dt) / k, rate, name
