"""The reduction layer: constraint-respecting velocities ``v = S(q) η`` and the reduced model.

Layers: :mod:`.maps` (velocity-map blocks and their composition), :mod:`.wheels`
(differential, omnidirectional/Swedish/mecanum, skid-steered and planar bases read from a
model's geometry), :mod:`.reduced`
(``D̄ η̇ + C̄ η + Ḡ = P τ``).  Depends on :mod:`mmdyn.dynamics` only.
"""

from .derivatives import ForwardDerivatives, ReducedDerivatives
from .maps import JointIdentity, LinearCoupling, Reduction, VelocityMap
from .reduced import ReducedDynamics, ReducedTerms
from .wheels import (
    DifferentialDrive,
    OmniDrive,
    PlanarBase,
    SkidSteer,
    SwedishDrive,
    Wheel,
    check_mecanum_angles,
    mecanum_roller_angles,
    wheel_geometry,
)

__all__ = [
    "DifferentialDrive",
    "ForwardDerivatives",
    "JointIdentity",
    "LinearCoupling",
    "OmniDrive",
    "PlanarBase",
    "ReducedDerivatives",
    "ReducedDynamics",
    "ReducedTerms",
    "Reduction",
    "SkidSteer",
    "SwedishDrive",
    "VelocityMap",
    "Wheel",
    "check_mecanum_angles",
    "mecanum_roller_angles",
    "wheel_geometry",
]
