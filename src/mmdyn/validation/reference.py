r"""Independent velocity terms: derived from a mass matrix alone, without Pinocchio.

A Coriolis matrix is not unique, but the vector :math:`C(q,\dot q)\dot q` is: it is a
quadratic form in the velocities, :math:`(C\dot q)_k = \sum_{i\le j} c_{k,ij}\,\dot q_i
\dot q_j`, and the coefficients :math:`c_{k,ij}` ("terms") are what two models can be
compared on, entry by entry.  :func:`quadratic_terms` extracts them from any function
:math:`\dot q \mapsto C\dot q` by polarisation (exact for a quadratic form).

The references below compute :math:`C\dot q` from a mass-matrix function by central
finite differences (step 1e-6), with no Pinocchio:

* :func:`christoffel` — true coordinates: the Christoffel form
  :math:`(\dot M \dot q - \tfrac12 \partial_q(\dot q^T M \dot q))`.
* :func:`euler_poincare_se2` — a planar base with **body-frame** twist
  :math:`\eta = (v_x, v_y, \omega)` (quasi-velocities) followed by joint rates, with the
  acceleration taken as the time derivative of the body components (omni eq. (25),
  Pinocchio's planar joint).  With base momentum :math:`p = (M\eta)_{0:3}` the
  Euler–Poincaré equations on SE(2) give

  .. math::
     (C\eta)_x = (\dot M\eta)_x - \omega p_y,\quad
     (C\eta)_y = (\dot M\eta)_y + \omega p_x,\quad
     (C\eta)_\omega = (\dot M\eta)_\omega - v_y p_x + v_x p_y,\quad
     (C\eta)_j = (\dot M\eta)_j - \tfrac12 \eta^T \partial_{\vartheta_j} M\, \eta,

  where :math:`M` depends only on the joint angles :math:`\vartheta`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["quadratic_terms", "term_labels", "christoffel", "euler_poincare_se2", "mdot_skew_violation"]

_STEP = 1e-6


def quadratic_terms(f: Callable[[np.ndarray], np.ndarray], n: int) -> np.ndarray:
    """Coefficients ``c[k, i, j]`` (i ≤ j) with ``f(qd)_k = Σ_{i≤j} c[k,i,j] qd_i qd_j``.

    ``f`` must be a quadratic form in ``qd`` (as ``qd ↦ C(q, qd) qd`` is).
    """
    eye = np.eye(n)
    single = [np.asarray(f(eye[i]), dtype=float) for i in range(n)]
    out = np.zeros((len(single[0]), n, n))
    for i in range(n):
        out[:, i, i] = single[i]
        for j in range(i + 1, n):
            out[:, i, j] = np.asarray(f(eye[i] + eye[j]), dtype=float) - single[i] - single[j]
    return out


def term_labels(names: list[str]) -> dict[tuple[int, int], str]:
    """``(i, j) -> "name_i*name_j"`` (i ≤ j) for velocity names."""
    n = len(names)
    return {(i, j): (f"{names[i]}^2" if i == j else f"{names[i]}*{names[j]}") for i in range(n) for j in range(i, n)}


def _dM(M: Callable[[np.ndarray], np.ndarray], q: np.ndarray, i: int) -> np.ndarray:
    e = np.zeros_like(q, dtype=float)
    e[i] = _STEP
    return (M(q + e) - M(q - e)) / (2 * _STEP)


def christoffel(M: Callable[[np.ndarray], np.ndarray], q: ArrayLike, qd: ArrayLike) -> np.ndarray:
    """C(q, q̇) q̇ of a system with kinetic energy ½ q̇ᵀ M(q) q̇ in true coordinates."""
    q, qd = np.asarray(q, float), np.asarray(qd, float)
    n = len(q)
    dM = [_dM(M, q, i) for i in range(n)]
    Mdot = sum(dM[i] * qd[i] for i in range(n))
    return Mdot @ qd - 0.5 * np.array([qd @ dM[k] @ qd for k in range(n)])


def euler_poincare_se2(
    M: Callable[[np.ndarray], np.ndarray], q: ArrayLike, eta: ArrayLike, joint_slice: slice = slice(3, None)
) -> np.ndarray:
    """C η for a planar base in body-frame twist (see the module docstring)."""
    q, eta = np.asarray(q, float), np.asarray(eta, float)
    idx = range(len(q))[joint_slice]
    dM = {i: _dM(M, q, i) for i in idx}
    Mq = M(q)
    out = sum((dM[i] * eta[i] for i in idx), np.zeros_like(Mq)) @ eta
    p = Mq[:3] @ eta
    vx, vy, w = eta[:3]
    out[0] -= w * p[1]
    out[1] += w * p[0]
    out[2] += -vy * p[0] + vx * p[1]
    for i in idx:
        out[i] -= 0.5 * eta @ dM[i] @ eta
    return out


def mdot_skew_violation(
    M: Callable[[np.ndarray], np.ndarray], C: Callable, q: ArrayLike, qd: ArrayLike, rates: ArrayLike | None = None
) -> float:
    """max |N + Nᵀ| / max|Ṁ| with N = Ṁ - 2C, Ṁ by central differences along ``rates``.

    ``rates`` is dq/dt for the configuration (default ``qd``; for quasi-velocities pass the
    true coordinate rates).  Zero (to rounding) iff Ṁ = C + Cᵀ.
    """
    q, qd = np.asarray(q, float), np.asarray(qd, float)
    r = qd if rates is None else np.asarray(rates, float)
    Mdot = (M(q + _STEP * r) - M(q - _STEP * r)) / (2 * _STEP)
    N = Mdot - 2 * C(q, qd)
    return float(np.abs(N + N.T).max() / max(np.abs(Mdot).max(), 1e-300))
