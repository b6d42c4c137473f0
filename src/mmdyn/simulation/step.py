r"""The physics of a simulation step, in one place.

The state is ``s = [x, η]``: tree coordinates ``x`` (:class:`~.coordinates.TreeCoordinates`,
``nv`` entries: world-frame base pose, then every joint angle) and the reduced
velocities ``η``.  Its rate, for actuator torques ``τ`` (N·m), is

.. math:: \dot x = W(\theta)\, S(q)\,\eta, \qquad \dot\eta = \text{plant.eta\_dot}(q, \eta, \tau),
          \qquad q = \text{to\_q}(x),

the kinematics always the robot's (``robot.v(q, η) = S(q) η``) and the dynamics the
*plant*'s: by default the robot itself (D̄⁻¹(Pτ - C̄η - Ḡ) from Pinocchio), or any object
with ``eta_dot(q, eta, tau)`` in the robot's coordinates (a perturbed robot, a paper's
printed model).

:class:`ZOHStep` advances ``s`` by one step ``dt`` (s) with classical RK4 and ``τ`` held
constant over the step (zero-order hold, as a digital controller applies it).  It is a
plain callable ``step(s, tau) -> s_next`` so it can be swapped for a faster one.  It is the
plain reference of the step (RK4 written once, :func:`~.integrators.rk4_step`); its compiled
twin is :class:`mmdyn.fast.FastZOHStep` (:func:`mmdyn.fast.step_for` decides; tested equal
≤ 1e-12), and the benchmark's baseline (:mod:`mmdyn.perf.reference`) runs it too.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..exceptions import InvalidArgumentError, SimulationSetupError
from .coordinates import TreeCoordinates
from .integrators import rk4_step

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["StateRate", "ZOHStep"]


class StateRate:
    """``ṡ = f(s, τ)`` for ``s = [x, η]`` (see the module docstring)."""

    def __init__(self, robot: MobileManipulator, plant: Any = None, coords: TreeCoordinates | None = None) -> None:
        self.robot = robot
        self.plant = robot if plant is None else plant
        if not callable(getattr(self.plant, "eta_dot", None)):
            raise SimulationSetupError(
                f"the plant must have eta_dot(q, eta, tau) (a robot, or a model in its "
                f"coordinates); got {type(self.plant).__name__}"
            )
        self.coords = TreeCoordinates(robot) if coords is None else coords
        self.nx = self.coords.nx
        self.n_eta = robot.n_eta

    def split(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(x, η)`` of state ``s`` (views)."""
        return s[: self.nx], s[self.nx :]

    def q(self, s: np.ndarray) -> np.ndarray:
        """Pinocchio configuration of state ``s``."""
        return self.coords.to_q(s[: self.nx])

    def __call__(self, s: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """ṡ = [W(θ) S(q) η, plant.eta_dot(q, η, τ)] at state ``s`` and torque ``τ`` (N·m)."""
        x, eta = s[: self.nx], s[self.nx :]
        q = self.coords.to_q(x)
        xdot = self.coords.rates(x, self.robot.v(q, eta))
        return np.concatenate([xdot, self.plant.eta_dot(q, eta, tau)])


class ZOHStep:
    """One RK4 step of ``ṡ = f(s, τ)`` with ``τ`` held over ``[t, t + dt]``.

    ``rate``: a :class:`StateRate`, or any ``f(s, tau) -> ṡ``; ``dt``: the step (s).
    """

    def __init__(self, rate: StateRate | Callable[[np.ndarray, np.ndarray], np.ndarray], dt: float) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise InvalidArgumentError(f"the step dt must be a positive number of seconds, got {dt!r}")
        self.rate = rate
        self.dt = float(dt)

    def __call__(self, s: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """The state one step ``dt`` after ``s`` with ``τ`` held: ``rk4_step(f(·, τ), s, dt)``."""
        rate = self.rate
        return rk4_step(lambda y: rate(y, tau), s, self.dt)
