r"""A crocoddyl state on the simulator's state ``s = [x, η]``.

``x`` are the tree coordinates of :class:`~mmdyn.simulation.TreeCoordinates` (world-frame
base pose ``[x, y, θ]``, then every joint angle: nv entries) and ``η`` the reduced
velocities (nη entries), so ``nx = ndx = nv + nη``: the same vector the simulator
integrates and :class:`~mmdyn.simulation.derivatives.StepDerivatives` differentiates.
Tree coordinates are Euclidean, so

* ``integrate(s, δs) = s + δs`` (Jacobians: identity);
* ``diff(s0, s1) = s1 - s0`` with the **angular** entries (θ and every continuous joint)
  wrapped to (-π, π]: the shortest rotation, so a heading measured as π - ε and a predicted
  -π + ε differ by 2ε, not 2π (Jacobians: ∓ identity, exact away from the wrap point, where
  the difference jumps by 2π and has no derivative).

``integrate(s0, diff(s0, s1)) = s1`` up to multiples of 2π on the angular entries (the same
configuration), tested.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..simulation.coordinates import TreeCoordinates
from .errors import crocoddyl

if TYPE_CHECKING:
    from ..robot import MobileManipulator

croc = crocoddyl()

__all__ = ["TreeState", "angular_mask", "wrap"]

_PI, _MINUS_PI, _TAU = float(np.pi), -float(np.pi), 2.0 * float(np.pi)


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-π, π]."""
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def angular_mask(robot: MobileManipulator) -> np.ndarray:
    """Boolean mask over s = [x, η]: True for θ and the continuous joints' angles."""
    coords = TreeCoordinates(robot)
    mask = np.zeros(coords.nx + robot.n_eta, dtype=bool)
    mask[2] = True
    mask[coords._jx2] = True
    return mask


class TreeState(croc.StateAbstract):
    """crocoddyl state on ``s = [x, η]`` (see the module docstring).

    Args:
        robot: a :class:`~mmdyn.MobileManipulator` whose joints after the planar root have one
            degree of freedom each (as :class:`~mmdyn.simulation.TreeCoordinates` needs).
    """

    def __init__(self, robot: MobileManipulator) -> None:
        self.coords = TreeCoordinates(robot)
        n = self.coords.nx + robot.n_eta
        croc.StateAbstract.__init__(self, n, n)
        self.robot = robot
        self.n_x = self.coords.nx
        self.mask = angular_mask(robot)
        self._ang = np.flatnonzero(self.mask)
        self._ang_list = self._ang.tolist()

    def zero(self) -> np.ndarray:
        """The zero state (crocoddyl's interface)."""
        return np.zeros(self.nx)

    def rand(self) -> np.ndarray:
        """A random state, angles in (-π, π] (crocoddyl's interface)."""
        s = np.random.uniform(-1.0, 1.0, self.nx)
        s[self._ang] *= np.pi
        return s

    def diff(self, x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
        """``x1 ⊖ x0``: the difference with angles wrapped to (-π, π]."""
        if x0.__class__ is np.ndarray and x1.__class__ is np.ndarray and x0.dtype == x1.dtype == np.float64:
            d = x1 - x0  # (crocoddyl's arrays: called per node per line-search trial)
        else:
            d = np.asarray(x1, dtype=float) - np.asarray(x0, dtype=float)
        item = d.item
        for i in self._ang_list:  # a few entries: scalar tests beat fancy indexing
            a = item(i)
            if not _MINUS_PI < a <= _PI:
                d[i] = _PI - np.mod(_PI - a, _TAU)
        return d

    def integrate(self, x: np.ndarray, dx: np.ndarray) -> np.ndarray:
        """``x ⊕ dx`` (plain addition: s is a vector space with periodic angles)."""
        return np.asarray(x, dtype=float) + np.asarray(dx, dtype=float)

    def Jdiff(self, x0: np.ndarray, x1: np.ndarray, firstsecond: Any = croc.Jcomponent.both) -> list[np.ndarray]:
        """Jacobians of :meth:`diff` in ``x0`` and/or ``x1`` (-I and I)."""
        eye = np.eye(self.ndx)
        if firstsecond == croc.Jcomponent.first:
            return [-eye]
        if firstsecond == croc.Jcomponent.second:
            return [eye]
        return [-eye, eye.copy()]

    def Jintegrate(self, x: np.ndarray, dx: np.ndarray, firstsecond: Any = croc.Jcomponent.both) -> list[np.ndarray]:
        """Jacobians of :meth:`integrate` in ``x`` and/or ``dx`` (identities)."""
        eye = np.eye(self.ndx)
        if firstsecond == croc.Jcomponent.both:
            return [eye, eye.copy()]
        return [eye]

    def JintegrateTransport(self, x: np.ndarray, dx: np.ndarray, Jin: np.ndarray, firstsecond: Any) -> np.ndarray:
        """``Jin`` unchanged: the tangent spaces are the same everywhere."""
        return Jin  # the tangent spaces are the same everywhere: nothing to transport

    def state_of(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """s = [x(q), η] (θ and continuous angles in (-π, π])."""
        return np.concatenate([self.coords.from_q(np.asarray(q, dtype=float)), np.asarray(eta, dtype=float)])
