"""mmdyn: dynamics and control of wheeled mobile manipulators, built on Pinocchio.

Start with :func:`mmdyn.load`::

    import mmdyn
    robot = mmdyn.load("diff")        # "omni", "tiago", or a URDF/xacro path
    red = robot.reduced(robot.neutral(), robot.zero_velocity())

Layers (each uses only the ones before it): :mod:`mmdyn.description` (URDF/xacro,
parameters) → :mod:`mmdyn.dynamics` (Pinocchio M, C, G) → :mod:`mmdyn.reduction`
(v = S(q) η, D̄, C̄, Ḡ, P) → :mod:`mmdyn.robot` (the :class:`MobileManipulator` facade) →
:mod:`mmdyn.trajectories`, :mod:`mmdyn.control` → :mod:`mmdyn.simulation` →
:mod:`mmdyn.reproduce`, :mod:`mmdyn.viz`, :mod:`mmdyn.validation` (with the papers' printed
models quarantined in :mod:`mmdyn.papers`), :mod:`mmdyn.perf` (benchmark),
:mod:`mmdyn.sweep` (gain tuning and Monte Carlo on Dask).
Conventions (frames, units, signs, q layout) are in :mod:`mmdyn.conventions`.
"""

from .description import MmdynWarning, known_robots
from .exceptions import (
    BaseDetectionError,
    DescriptionError,
    DescriptionFileNotFoundError,
    DimensionError,
    GainError,
    InvalidStateError,
    JointNotFoundError,
    MeshNotFoundError,
    MmdynError,
    NonPhysicalDescriptionError,
    NonPhysicalInertiaError,
    ParameterError,
    SimulationDivergedError,
    SweepError,
    SweepResumeError,
    TrajectoryError,
    UndefinedHeadingError,
    UnknownCaseError,
    UnknownParameterError,
    UnknownRobotError,
    UnreachableTargetError,
    UntrustedXacroError,
)
from .robot import MobileManipulator, load

__version__ = "0.1.0"

__all__ = [
    "BaseDetectionError",
    "DescriptionError",
    "DescriptionFileNotFoundError",
    "DimensionError",
    "GainError",
    "InvalidStateError",
    "JointNotFoundError",
    "MeshNotFoundError",
    "MmdynError",
    "MmdynWarning",
    "MobileManipulator",
    "NonPhysicalDescriptionError",
    "NonPhysicalInertiaError",
    "ParameterError",
    "SimulationDivergedError",
    "SweepError",
    "SweepResumeError",
    "TrajectoryError",
    "UndefinedHeadingError",
    "UnknownCaseError",
    "UnknownParameterError",
    "UnknownRobotError",
    "UnreachableTargetError",
    "UntrustedXacroError",
    "__version__",
    "known_robots",
    "load",
]
