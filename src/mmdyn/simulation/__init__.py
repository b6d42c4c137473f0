"""Simulation: vector-space tree coordinates and fixed-step integrators."""

from .coordinates import TreeCoordinates
from .integrators import rk4_step

__all__ = ["TreeCoordinates", "rk4_step"]
