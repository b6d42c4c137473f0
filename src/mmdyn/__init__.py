"""mmdyn: dynamics and control of wheeled mobile manipulators, built on Pinocchio.

Start with :func:`mmdyn.load`::

    import mmdyn
    robot = mmdyn.load("diff")        # "omni", "tiago", or a URDF/xacro path
    red = robot.reduced(robot.neutral(), robot.zero_velocity())

Layers (each uses only the ones before it): :mod:`mmdyn.description` (URDF/xacro,
parameters) → :mod:`mmdyn.dynamics` (Pinocchio M, C, G) → :mod:`mmdyn.reduction`
(v = S(q) η, D̄, C̄, Ḡ, P) → :mod:`mmdyn.robot` (the :class:`MobileManipulator` facade) →
:mod:`mmdyn.kinematics` (forward / inverse kinematics of the end effector) →
:mod:`mmdyn.trajectories`, :mod:`mmdyn.control` → :mod:`mmdyn.simulation` →
:mod:`mmdyn.reproduce`, :mod:`mmdyn.viz`, :mod:`mmdyn.validation` (with the papers' printed
models quarantined in :mod:`mmdyn.papers`), :mod:`mmdyn.perf` (benchmark),
:mod:`mmdyn.sweep` (gain tuning and Monte Carlo on Dask).
Conventions (frames, units, signs, q layout) are in :mod:`mmdyn.conventions`.
"""

from ._lazy import lazy_exports

lazy_exports(__name__, {
    ".description": ("MmdynWarning", "known_robots"),
    ".kinematics": ("IKResult", "forward_kinematics", "inverse_kinematics"),
    ".robot": ("MobileManipulator", "load"),
    ".options": ("LoadOptions",),
})  # fmt: skip
from .exceptions import (
    AddressError,
    BaseDetectionError,
    DescriptionError,
    DescriptionFileNotFoundError,
    DescriptionTooLargeError,
    DimensionError,
    FolderBusyError,
    ForeignFilesError,
    GainError,
    IKError,
    InvalidStateError,
    JointNotFoundError,
    MeshNotFoundError,
    MissingDependencyError,
    MmdynError,
    ModelMismatchError,
    NonPhysicalDescriptionError,
    NonPhysicalInertiaError,
    NumericOverflowError,
    OutputLinkError,
    OutputPathError,
    OutputWriteError,
    ParameterError,
    ResourceLimitError,
    RobotArgumentError,
    SimulationDivergedError,
    SimulationSetupError,
    SingularInertiaError,
    SweepError,
    SweepResumeError,
    TrajectoryError,
    UndefinedHeadingError,
    UnknownCaseError,
    UnknownParameterError,
    UnknownRobotError,
    UnreachableTargetError,
    UntrustedXacroError,
    XacroSubstitutionError,
)

__version__ = "0.1.0"

__all__ = [
    "AddressError",
    "BaseDetectionError",
    "DescriptionError",
    "DescriptionFileNotFoundError",
    "DescriptionTooLargeError",
    "DimensionError",
    "FolderBusyError",
    "ForeignFilesError",
    "GainError",
    "IKError",
    "IKResult",
    "InvalidStateError",
    "JointNotFoundError",
    "MeshNotFoundError",
    "MissingDependencyError",
    "MmdynError",
    "MmdynWarning",
    "MobileManipulator",
    "ModelMismatchError",
    "NonPhysicalDescriptionError",
    "NonPhysicalInertiaError",
    "NumericOverflowError",
    "OutputLinkError",
    "OutputPathError",
    "OutputWriteError",
    "ParameterError",
    "ResourceLimitError",
    "RobotArgumentError",
    "SimulationDivergedError",
    "SimulationSetupError",
    "SingularInertiaError",
    "SweepError",
    "SweepResumeError",
    "TrajectoryError",
    "UndefinedHeadingError",
    "UnknownCaseError",
    "UnknownParameterError",
    "UnknownRobotError",
    "UnreachableTargetError",
    "UntrustedXacroError",
    "XacroSubstitutionError",
    "__version__",
    "forward_kinematics",
    "inverse_kinematics",
    "known_robots",
    "load",
    "LoadOptions",
]
