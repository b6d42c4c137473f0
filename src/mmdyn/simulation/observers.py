"""Observers: objects told about a simulation as it runs (live plots, meshcat streaming).

A simulation runner calls, for every observer:

* ``start(robot, info)`` once before the first step; ``info`` is a dict that may hold
  ``"dt"`` (s), ``"t_final"`` (s), ``"case"`` (str) and ``"paths"``: named (N, 3) arrays of
  world points to draw, e.g. ``{"base_desired": ..., "ee_desired": ...}``;
* ``update(t, q, eta, tau)`` after each step (t in s, q Pinocchio configuration, η, τ);
* ``close()`` once at the end, also when the run fails.

Observers must be cheap or throttle themselves, and must never block the simulation
(for example on a browser that never connects).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

__all__ = ["Observer"]


class Observer(Protocol):
    """What a simulation runner tells about a run (see the module docstring)."""

    def start(self, robot: Any, info: dict[str, Any]) -> None:
        """Once before the first step: the robot and the run's ``info`` (``dt``, ``t_final``, ``paths``, ...)."""
        ...

    def update(self, t: float, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> None:
        """After each step: time (s), configuration, reduced velocities and the torque applied."""
        ...

    def close(self) -> None:
        """Once at the end of the run, also when it fails."""
        ...
