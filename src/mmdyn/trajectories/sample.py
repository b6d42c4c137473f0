"""What a reference trajectory gives at a time: desired coordinates and velocities.

Coordinates are the papers' minimal ones, ``ξ = [x, y, θ, joint angles...]`` (world-frame
base pose in m, m, rad; joint angles in rad; the same order as
``robot.coordinates(q)``).  ``eta``/``eta_dot`` are the desired reduced velocities in the
robot's η coordinates (``robot.eta_names``) and their rates.

Every field has shape ``t.shape + (n,)``: a scalar ``t`` gives vectors, an array of N
times gives (N, n) arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["ReferenceSample", "wrap_angle"]


@dataclass(frozen=True)
class ReferenceSample:
    """A reference at one time or an array of times: ξ_d and its rates, η_d and η̇_d."""

    t: np.ndarray  #: time (s)
    q: np.ndarray  #: desired ξ_d (m, rad)
    qdot: np.ndarray  #: ξ̇_d (m/s, rad/s), world-frame base rates
    qddot: np.ndarray  #: ξ̈_d (m/s², rad/s²)
    eta: np.ndarray  #: desired η_d in the robot's η coordinates
    eta_dot: np.ndarray  #: η̇_d

    def row(self, k: int) -> ReferenceSample:
        """The sample at the ``k``-th time of a sample over an array of times."""
        return ReferenceSample(self.t[k], self.q[k], self.qdot[k], self.qddot[k], self.eta[k], self.eta_dot[k])


def wrap_angle(a: float | ArrayLike) -> float | np.ndarray:
    """Angles wrapped into (-π, π] (rad); for heading errors θ_d - θ."""
    if isinstance(a, (float, np.floating)):  # the controllers' scalar case, without array overhead
        return math.pi - (math.pi - float(a)) % (2 * math.pi)
    a = np.asarray(a, dtype=float)
    return np.pi - np.mod(np.pi - a, 2 * np.pi)
