"""Vector-space coordinates for integrating a mobile manipulator's motion.

Pinocchio's configuration lives on a manifold (cos/sin pairs), so ``q + v*dt`` is wrong.
For robots whose joints all have one degree of freedom after the planar root (both
papers' robots, TIAGo, most mobile manipulators), the **tree coordinates**

    x = [x, y, θ, φ_1, ..., φ_k]   (world-frame base pose, then every joint angle, nv entries)

are a vector space: integrators can add them.  Their rates are
``ẋ = W(θ) v`` with ``W = blockdiag(R(θ), I)`` (body twist → world rates).  Because the
map is exact, a classical RK4 on ``(x, η)`` keeps its fourth order (a stage-wise
``pinocchio.integrate`` would not, the stage velocities being in different body frames).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..conventions import rotate
from ..exceptions import RobotMismatchError

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["TreeCoordinates"]


class TreeCoordinates:
    """Conversions between Pinocchio ``q`` and tree coordinates ``x`` for one robot.

    A joint after the planar root with more than one degree of freedom raises
    :class:`~mmdyn.exceptions.RobotMismatchError` (an :class:`~mmdyn.exceptions.MmdynError`)."""

    def __init__(self, robot: MobileManipulator) -> None:
        model = robot.model
        self.model = model
        self.nx = model.nv
        idx_q, kinds = [], []
        for j in range(2, model.njoints):
            if model.nvs[j] != 1:
                raise RobotMismatchError(
                    f"joint {model.names[j]!r} has {model.nvs[j]} DOF; tree coordinates need 1-DOF joints "
                    f"after the planar root: describe it as a chain of 1-DOF joints (a spherical joint as three "
                    f"revolute ones)"
                )
            idx_q.append(model.idx_qs[j])
            kinds.append(model.nqs[j])  # 1: angle/position, 2: cos/sin (continuous)
        self._iq = np.array(idx_q, dtype=int)
        self._cont = np.array(kinds) == 2
        self._iq1 = self._iq[~self._cont]
        self._iq2 = self._iq[self._cont]
        self._jx1 = 3 + np.flatnonzero(~self._cont)
        self._jx2 = 3 + np.flatnonzero(self._cont)

    def from_q(self, q: np.ndarray) -> np.ndarray:
        """x from q (angles of continuous joints and θ in (-π, π])."""
        x = np.empty(self.nx)
        x[0], x[1] = q[0], q[1]
        x[2] = np.arctan2(q[3], q[2])
        x[self._jx1] = q[self._iq1]
        x[self._jx2] = np.arctan2(q[self._iq2 + 1], q[self._iq2])
        return x

    def to_q(self, x: np.ndarray) -> np.ndarray:
        """q from x."""
        q = np.empty(self.model.nq)
        q[0], q[1] = x[0], x[1]
        q[2], q[3] = np.cos(x[2]), np.sin(x[2])
        q[self._iq1] = x[self._jx1]
        a = x[self._jx2]
        q[self._iq2] = np.cos(a)
        q[self._iq2 + 1] = np.sin(a)
        return q

    def rates(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """ẋ = W(θ) v: world-frame base rates, then the joint rates."""
        xd = np.array(v, dtype=float)
        xd[0], xd[1] = rotate(x[2], v[0], v[1])
        return xd
