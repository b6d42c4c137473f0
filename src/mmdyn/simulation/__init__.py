"""Simulation: vector-space tree coordinates and fixed-step integrators."""

from .coordinates import TreeCoordinates
from .integrators import rk4_step
from .observers import Observer

__all__ = ["Observer", "TreeCoordinates", "rk4_step"]
