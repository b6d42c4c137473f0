"""Fixed-step integrators on vector states.

:func:`rk4_step` is the one plain classical Runge-Kutta step of mmdyn: the simulation's plain
step (:class:`~.step.ZOHStep`) and the benchmark's baseline run it; the compiled step of
:mod:`mmdyn.fast.step` is its twin (tested equal ≤ 1e-12).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["rk4_step"]


def rk4_step(f: Callable[[np.ndarray], np.ndarray], s: np.ndarray, dt: float) -> np.ndarray:
    """One classical Runge-Kutta 4 step of ``ṡ = f(s)`` (inputs held over the step)."""
    k1 = f(s)
    k2 = f(s + 0.5 * dt * k1)
    k3 = f(s + 0.5 * dt * k2)
    k4 = f(s + dt * k3)
    return s + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
