r"""Computed torque with unactuated reduced coordinates (collocated partial feedback linearisation).

A robot with passive joints kept as reduced coordinates (``suspension="passive"``,
:mod:`mmdyn.reduction.passive`) has η entries no actuator reaches: their rows of
``P = SᵀB`` are zero.  Computed torque cannot prescribe their accelerations; it prescribes
the actuated ones, ``η̇_a = a_a``, and lets the dynamics give the others.  With the split
``η = (η_a, η_u)`` of ``D̄ η̇ + h = P τ`` (``P_u = 0``):

.. math::

    \dot\eta_u = -\bar D_{uu}^{-1}\,(h_u + \bar D_{ua}\, a_a), \qquad
    P_a\,\tau = \bar D_{aa}\, a_a + \bar D_{au}\,\dot\eta_u + h_a ,

(Spong's collocated partial feedback linearisation), so with an exact model the actuated
closed loop is the fully actuated one; the desired accelerations of the unactuated entries
are ignored (their motion is the passive joints' own: a damped spring for a suspension).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..exceptions import MmdynError

__all__ = ["unactuated_rows", "collocated_torque"]


def unactuated_rows(P: np.ndarray) -> np.ndarray:
    """Boolean mask of the rows of ``P`` that are exactly zero (η entries no actuator reaches)."""
    return ~np.any(np.asarray(P) != 0.0, axis=1)


def collocated_torque(red: Any, a: np.ndarray, unactuated: np.ndarray) -> np.ndarray:
    """τ realising the actuated accelerations ``a[~unactuated]`` (see the module docstring).

    ``red``: reduced terms with ``.D``, ``.h``, ``.P``; raises :class:`MmdynError` if the
    actuated rows of P are not of full row rank.
    """
    u = np.asarray(unactuated, dtype=bool)
    ia, iu = np.flatnonzero(~u), np.flatnonzero(u)
    D, h, P = np.asarray(red.D), np.asarray(red.h), np.asarray(red.P, dtype=float)
    a = np.asarray(a, dtype=float)
    acc_u = -np.linalg.solve(D[np.ix_(iu, iu)], h[iu] + D[np.ix_(iu, ia)] @ a[ia])
    rhs = D[np.ix_(ia, ia)] @ a[ia] + D[np.ix_(ia, iu)] @ acc_u + h[ia]
    Pa = P[ia]
    tau, _, rank, _ = np.linalg.lstsq(Pa, rhs, rcond=None)
    if rank < Pa.shape[0]:
        raise MmdynError(
            f"computed torque: the {Pa.shape[0]} actuated reduced velocities need P's actuated rows of full row rank; "
            f"they have rank {rank} (besides the {iu.size} unactuated η entries): the robot is under-actuated"
        )
    return tau
