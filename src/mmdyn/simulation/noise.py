"""Measurement noise: what the controller sees is the true state plus Gaussian noise.

Noise is added to the *independent* coordinates (base x, y in m; heading θ and the
independent joint angles in rad) and to every entry of η (m/s or rad/s by its unit); the
closed chain's passive joints are then re-closed from the noisy independent ones, so the
measured configuration is a valid one.  Wheel angles are left as they are (they do not
enter the dynamics).  Draws come from a seeded ``numpy.random.Generator``: runs repeat.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..exceptions import SimulationSetupError

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from .coordinates import TreeCoordinates

__all__ = ["MeasurementNoise"]


@dataclass
class MeasurementNoise:
    """Standard deviations: ``position`` (m), ``angle`` (rad), ``linear_velocity`` (m/s),
    ``angular_velocity`` (rad/s); ``seed`` for the generator.

    A negative or non-finite deviation raises :class:`~mmdyn.exceptions.SimulationSetupError`
    (a ``ValueError``)."""

    position: float = 0.0
    angle: float = 0.0
    linear_velocity: float = 0.0
    angular_velocity: float = 0.0
    seed: int = 0
    rng: np.random.Generator = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("position", "angle", "linear_velocity", "angular_velocity"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise SimulationSetupError(
                    f"noise {name} must be a standard deviation >= 0, got {v!r}; pass a finite value >= 0 "
                    f"(0 adds no noise)"
                )
        self.rng = np.random.default_rng(self.seed)
        self._robot: MobileManipulator | None = None

    def as_dict(self) -> dict[str, Any]:
        """The deviations (with their units in the keys) and the seed, for a run's metadata."""
        return {
            "position_m": self.position,
            "angle_rad": self.angle,
            "linear_velocity_m_s": self.linear_velocity,
            "angular_velocity_rad_s": self.angular_velocity,
            "seed": self.seed,
        }

    def _bind(self, robot: MobileManipulator) -> None:
        model = robot.model
        self._robot = robot
        idx = [0, 1, 2] + [int(model.idx_vs[model.getJointId(n)]) for n in robot.independent_joints]
        self._x_idx = np.array(idx)
        self._x_std = np.array([self.position, self.position] + [self.angle] * (len(idx) - 2))
        self._eta_std = np.array(
            [self.linear_velocity if u == "m/s" else self.angular_velocity for u in robot.eta_units]
        )

    def measure(
        self, robot: MobileManipulator, coords: TreeCoordinates, x: np.ndarray, eta: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(noisy q, noisy η) for true tree coordinates ``x`` and velocities ``eta``."""
        if self._robot is not robot:
            self._bind(robot)
        xm = np.array(x, dtype=float)
        xm[self._x_idx] += self._x_std * self.rng.standard_normal(self._x_idx.size)
        q = robot.close(coords.to_q(xm))
        return q, eta + self._eta_std * self.rng.standard_normal(eta.size)
