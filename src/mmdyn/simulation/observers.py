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
    def start(self, robot: Any, info: dict[str, Any]) -> None: ...

    def update(self, t: float, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> None: ...

    def close(self) -> None: ...
