"""Simulation: vector-space tree coordinates, fixed-step integrators, closed-loop runs.

* :mod:`.coordinates` — :class:`TreeCoordinates` (x ↔ q, ẋ = W(θ) v).
* :mod:`.integrators` — :func:`rk4_step`.
* :mod:`.step` — the physics of one step: :class:`StateRate` (ṡ = f(s, τ)),
  :class:`ZOHStep` (RK4 with τ held over the step).
* :mod:`.runner` — :func:`simulate` (RK4 + zero-order hold, observers, divergence
  detection, progress bar) and :func:`simulate_continuous` (solve_ivp cross-check).
* :mod:`.failure` — why a step failed (the torque, the velocities or a singular plant D̄).
* :mod:`.noise` — :class:`MeasurementNoise`; :mod:`.monitor` — :class:`DivergenceMonitor`;
  :mod:`.result` — :class:`SimulationResult` (atomic npz + JSON).
* :mod:`.observers` — the :class:`Observer` protocol.
"""

from .coordinates import TreeCoordinates
from .integrators import rk4_step
from .monitor import DivergenceMonitor
from .noise import MeasurementNoise
from .observers import Observer
from .result import SimulationResult
from .runner import simulate, simulate_continuous
from .step import StateRate, ZOHStep

__all__ = [
    "DivergenceMonitor",
    "MeasurementNoise",
    "Observer",
    "SimulationResult",
    "StateRate",
    "TreeCoordinates",
    "ZOHStep",
    "rk4_step",
    "simulate",
    "simulate_continuous",
]
