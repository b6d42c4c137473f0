"""Exceptions raised by mmdyn.

Every error mmdyn raises on purpose derives from :class:`MmdynError`, and its message
says what is wrong and how to fix it.  Catch :class:`MmdynError` to handle them all.
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Iterable
from typing import Any

__all__ = [
    "MmdynError",
    "UnknownRobotError",
    "DescriptionError",
    "ParameterError",
    "NonPhysicalInertiaError",
    "JointNotFoundError",
    "FrameNotFoundError",
    "BaseDetectionError",
    "DimensionError",
    "InvalidStateError",
    "TrajectoryError",
    "UnreachableTargetError",
    "UndefinedHeadingError",
    "GainError",
    "SimulationDivergedError",
    "UnknownCaseError",
    "SweepError",
    "UnknownParameterError",
    "SweepResumeError",
    "OutputPathError",
    "ForeignFilesError",
    "FolderBusyError",
    "OutputLinkError",
    "OutputWriteError",
    "ResourceLimitError",
    "AddressError",
    "SimulationSetupError",
    "NumericOverflowError",
    "DescriptionFileNotFoundError",
    "UntrustedXacroError",
    "MeshNotFoundError",
    "NonPhysicalDescriptionError",
    "MissingDependencyError",
    "MimicError",
    "CasterGeometryError",
    "InvalidArgumentError",
    "RobotMismatchError",
    "UnsupportedOperationError",
    "close_matches",
]


def close_matches(name: str, candidates: Iterable[str], n: int = 3) -> list[str]:
    """Names in ``candidates`` that look like ``name`` (for "did you mean" hints)."""
    return difflib.get_close_matches(name, list(candidates), n=n, cutoff=0.6)


def _did_you_mean(name: str, candidates: Iterable[str]) -> str:
    matches = close_matches(name, candidates)
    return f" Did you mean {', '.join(repr(m) for m in matches)}?" if matches else ""


class MmdynError(Exception):
    """Base class of the errors mmdyn raises on purpose."""


class UnknownRobotError(MmdynError, KeyError):
    """A robot name that is neither a built-in robot nor an existing file."""

    def __init__(self, name: str, known: Iterable[str]) -> None:
        self.name = name
        self.known = sorted(known)
        super().__init__(name)

    def __str__(self) -> str:
        return (
            f"unknown robot {self.name!r}.{_did_you_mean(self.name, self.known)} "
            f"Known robots: {', '.join(self.known)}; or give the path of a URDF "
            f"(.urdf) or xacro (.xacro) file."
        )


class DescriptionError(MmdynError):
    """A robot description (URDF or xacro) that cannot be read: says which file and what."""


class ParameterError(MmdynError):
    """A parameter file (or parameter override) with a missing, unknown or invalid entry."""


class NonPhysicalInertiaError(ParameterError):
    """An inertia no rigid body can have: names the link and the violated condition."""

    def __init__(self, link: str, condition: str, detail: str, source: str | None = None) -> None:
        self.link = link
        self.condition = condition
        self.detail = detail
        self.source = source
        super().__init__(link, condition, detail)

    def __str__(self) -> str:
        where = f"{self.source}: " if self.source else ""
        return (
            f"{where}link {self.link!r} has a non-physical inertia: {self.condition} "
            f"violated ({self.detail}). Fix the inertia; or, to keep it deliberately "
            f"(for example to reproduce a paper), list the link under "
            f"'waive_physicality' in the parameter file with the reason."
        )


class JointNotFoundError(MmdynError, KeyError):
    """A joint name that the model does not have; lists the joints it does have."""

    def __init__(self, name: str, available: Iterable[str], role: str = "joint") -> None:
        self.name = name
        self.available = list(available)
        self.role = role
        super().__init__(name)

    def __str__(self) -> str:
        return (
            f"no {self.role} named {self.name!r} in the model."
            f"{_did_you_mean(self.name, self.available)} "
            f"Joints of the model: {', '.join(self.available)}."
        )


class FrameNotFoundError(MmdynError, KeyError):
    """A frame name (``ee_frame=``) that the model does not have; suggests close names."""

    def __init__(self, name: str, available: Iterable[str], links: Iterable[str] = ()):
        self.name = name
        self.available = list(available)
        self.links = list(links)
        super().__init__(name)

    def __str__(self) -> str:
        hint = _did_you_mean(self.name, self.available)
        if not hint:  # no close spelling: the link frames whose words it shares, else a few link frames
            words = {w for w in self.name.lower().replace("-", "_").split("_") if len(w) > 1}
            near = [n for n in self.links if words & set(n.lower().split("_"))][:6] or self.links[-6:]
            hint = f" Close candidates: {', '.join(repr(n) for n in near)}." if near else ""
        return (
            f"no frame named {self.name!r} in the model (ee_frame=, --ee-frame).{hint} "
            f'`mmdyn info ROBOT --json` lists the frames under "frames"; omit ee_frame for the documented guess.'
        )


class BaseDetectionError(MmdynError):
    """The wheeled base could not be identified from the description."""


class DimensionError(MmdynError, ValueError):
    """An array with the wrong shape for the robot (q, v, η, τ ...)."""


class InvalidStateError(MmdynError, ValueError):
    """A state that is not finite or not on the configuration manifold."""


class TrajectoryError(MmdynError, ValueError):
    """A reference trajectory that cannot be followed (base class of the two below)."""


class UnreachableTargetError(TrajectoryError):
    """An end-effector target outside the arm's reach: names the time and by how much."""

    def __init__(self, message: str, *, t: float, excess: float) -> None:
        self.t = float(t)
        self.excess = float(excess)
        super().__init__(message)


class UndefinedHeadingError(TrajectoryError):
    """A base reference that stops (v_d = 0), where the heading θ_d = atan2(ẏ_d, ẋ_d) and
    its rate are undefined: names the time and the speed."""

    def __init__(self, message: str, *, t: float, speed: float) -> None:
        self.t = float(t)
        self.speed = float(speed)
        super().__init__(message)


class GainError(MmdynError, ValueError):
    """Controller gains that are not finite and positive (or have the wrong shape)."""


class SimulationDivergedError(MmdynError):
    """A simulation that blew up: says when (time and step), what, and by how much."""

    def __init__(
        self,
        message: str,
        *,
        t: float,
        step: int,
        what: str,
        value: float | None = None,
        tolerance: float | None = None,
    ) -> None:
        self.t = float(t)
        self.step = int(step)
        self.what = what
        self.value = value
        self.tolerance = tolerance
        super().__init__(message)


class UnknownCaseError(MmdynError, KeyError):
    """A reproduction case name that does not exist; lists the cases that do."""

    def __init__(self, name: str, known: Iterable[str]) -> None:
        self.name = name
        self.known = list(known)
        super().__init__(name)

    def __str__(self) -> str:
        return f"unknown case {self.name!r}.{_did_you_mean(self.name, self.known)} Cases: {', '.join(self.known)}."


class SweepError(MmdynError, ValueError):
    """A sweep or tuning request that cannot run as given (bad grid syntax, bounds, options):
    says which option and what a valid one looks like."""


class UnknownParameterError(SweepError, KeyError):
    """A swept parameter name the case does not have; lists the ones it does have."""

    def __init__(self, name: str, known: Iterable[str], case: str) -> None:
        self.name = name
        self.known = list(known)
        self.case = case
        super().__init__(name)

    def __str__(self) -> str:
        return (
            f"case {self.case!r} has no parameter {self.name!r}.{_did_you_mean(self.name, self.known)} "
            f"Parameters of {self.case}: {', '.join(self.known)} "
            f"(`mmdyn sweep {self.case} --list-params` describes them)."
        )


class SweepResumeError(SweepError):
    """``--resume`` of an output folder that holds a different sweep (or none that can be read)."""


class OutputPathError(MmdynError):
    """An output path that cannot be written: it is a file, sits under a file, or the folder
    cannot be created or written (names the path and the option to change)."""


class ForeignFilesError(OutputPathError):
    """An output folder holding files mmdyn did not write there (not in its manifest):
    refused unless ``--force`` / ``force=True``, so nothing of the user's is overwritten."""


class FolderBusyError(OutputPathError):
    """An output folder another mmdyn process is writing (its lock is held): names the pid."""


class OutputLinkError(OutputPathError):
    """A symbolic link (or another file that is not what mmdyn writes) where mmdyn would write:
    the output folder's lock file, a file or folder inside an output folder, or an output
    folder that is a dangling link.  mmdyn never writes through a link in an output folder;
    names the link, where it points, and the fix (remove it, or choose another folder)."""


class OutputWriteError(OutputPathError, OSError):
    """Writing a result file failed (disk full, quota, permission, read-only disk): names the
    path, the system's reason and the fix.  Also an :class:`OSError` (``errno`` is set), as
    the failure was before; the destination is left as it was."""


class AddressError(MmdynError, ValueError):
    """A network address mmdyn cannot use: a Dask scheduler that is not ``tcp://`` /
    ``tls://`` / ``HOST:PORT``, a ``--host`` this machine cannot listen on."""


class SimulationSetupError(MmdynError, ValueError):
    """Arguments of :func:`mmdyn.simulation.simulate` that cannot make a run (dt, t_final,
    state sizes): says which and what a valid one looks like."""


class ResourceLimitError(SimulationSetupError):
    """A request that would allocate or run more than a cap — a run whose arrays exceed the
    memory or step cap, a sweep's number of runs — gives the size, the cap and the option or
    keyword that raises it (``steps``/``nbytes``/``cap`` are set for simulation runs)."""

    def __init__(
        self, message: str, *, steps: int | None = None, nbytes: int | None = None, cap: str | None = None
    ) -> None:
        self.steps = None if steps is None else int(steps)
        self.nbytes = None if nbytes is None else int(nbytes)
        self.cap = cap
        super().__init__(message)


class NumericOverflowError(MmdynError, ArithmeticError):
    """Finite inputs whose result overflows the floating-point range (η̇ = ±inf or NaN):
    names the quantity at fault (``"tau"``, ``"eta"``, ``"q"``), its entry and value."""

    def __init__(self, message: str, *, quantity: str, name: str | None = None, value: float | None = None) -> None:
        self.quantity = quantity
        self.name = name
        self.value = value
        super().__init__(message)


class DescriptionFileNotFoundError(UnknownRobotError, DescriptionError):
    """A robot given by a path (``/x/robot.urdf``, ``arm.xacro``) that does not exist.

    A subclass of :class:`UnknownRobotError` (what mmdyn raised for it before) and of
    :class:`DescriptionError`."""

    def __init__(self, path: str | os.PathLike[str], what: str = "robot file") -> None:
        self.path = str(path)
        self.what = what
        super().__init__(self.path, ())

    def __str__(self) -> str:
        return (
            f"file not found: {self.path} ({self.what}); check the path, or give a built-in "
            f"robot name (`mmdyn robots` lists them)"
        )


class UntrustedXacroError(DescriptionError):
    """A xacro from outside mmdyn's own ``urdf/`` that tried what an untrusted file may not
    (Python builtins, the environment, files outside its folder tree) or exceeded the time
    or memory bound of its expansion; says what, and how to opt in (``trusted=True``)."""


class XacroSubstitutionError(DescriptionError):
    """A ``$(find PKG)`` whose package is not among the robot's packages, or an ``$(env X)``
    whose variable was not given (``--xacro-env``); names it, the file, and the fix
    (``--package-dir``, ``--stub-package``, ``--xacro-env``)."""


class MeshNotFoundError(DescriptionError):
    """A mesh of the description (``package://...`` or a path) that is not on disk; names
    the mesh, where mmdyn looked, and how to fix it (``package_dirs``, or the path)."""


class NonPhysicalDescriptionError(NonPhysicalInertiaError):
    """A link no rigid body can be (NaN/inf or negative mass, an inertia that is not
    positive semi-definite), in any description: names the link, the condition, and the
    fix — or the explicit per-link opt-out ``allow_nonphysical={link: reason}`` (never
    for a NaN or infinite value)."""

    def __init__(
        self, link: str, condition: str, detail: str, source: str | None = None, *, waived_by_file: bool = False
    ) -> None:
        self.waived_by_file = waived_by_file
        super().__init__(link, condition, detail, source)

    def __str__(self) -> str:
        where = f"{self.source}: " if self.source else ""
        head = f"{where}link {self.link!r} is not physical: {self.condition} violated ({self.detail})."
        if self.condition == "finiteness":
            return f"{head} Fix the value in the link's <inertial>; NaN and infinity cannot be simulated."
        note = " (Its waive_physicality entry covers the triangle inequality only.)" if self.waived_by_file else ""
        return (
            f"{head}{note} Fix the link's <inertial>; or, to load it anyway, pass "
            f"allow_nonphysical={{{self.link!r}: 'why'}} to mmdyn.load."
        )


class MissingDependencyError(MmdynError, ImportError):
    """An optional package that a feature needs is not installed; the message names the
    extra that installs it (``pip install 'mmdyn[validate]'``, ...; see :mod:`mmdyn.optional`)."""


class MimicError(DescriptionError):
    """A ``<mimic>`` joint that cannot be coupled: a mimic loop, or a mimic of a missing joint
    (the message names both joints)."""


class CasterGeometryError(BaseDetectionError):
    """A passive caster whose geometry gives no rolling model (e.g. zero swivel offset);
    the message names the joint and the geometry."""


class InvalidArgumentError(MmdynError, ValueError):
    """A keyword argument whose value is outside its allowed set (e.g. ``frame`` not ``"world"``
    or ``"body"``): the message names the argument, the value given and the allowed ones."""


class RobotMismatchError(MmdynError, ValueError):
    """A robot that a model or function is not made for (e.g. the paper's closed-form diff model
    given the omni robot): the message names the robot it needs."""


class UnsupportedOperationError(MmdynError, NotImplementedError):
    """An operation this object does not do (a recorded scene asked to capture an image, a
    :class:`~mmdyn.ocp.costs.Cost` subclass without ``residual``): says what, and what does it."""


class TableRowError(SweepError):
    """A row of a sweep's results table that does not fit it: a line of the CSV that does not
    parse (a torn write, a hand edit: dropped and run again on ``--resume``), or a row with
    columns the table does not have; says which cell or columns."""


class ExecutorStateError(MmdynError, RuntimeError):
    """A sweep executor used outside its ``with`` block (not started, or already closed): says
    how to use it (``with make_executor(...) as ex: ex.imap_unordered(...)``)."""


__all__ += ["TableRowError", "ExecutorStateError"]


class IKError(MmdynError):
    """Inverse kinematics that did not reach its target (:func:`mmdyn.kinematics.inverse_kinematics`):
    names the frame, the residual reached and the fixes.  ``.result`` holds the
    :class:`~mmdyn.kinematics.IKResult` (``converged=False``) where the solver stopped."""

    def __init__(self, result: Any, target: Any, joints: str, tol: float):  # an IKResult; the target array
        self.result = result
        self.frame = result.frame
        self.residual = result.residual
        self.target = target
        self.joints = joints
        self.tol = tol
        super().__init__(result.frame)

    def __str__(self) -> str:
        r = self.result
        rot = "" if r.orientation_error is None else f", rotation error {r.orientation_error:.3g} rad"
        more = "" if self.joints == "all" else " joints='all' (let the base move),"
        return (
            f"inverse kinematics of frame {r.frame!r} did not reach target {list(map(float, self.target))} "
            f"(m): residual {r.residual:.3g} > tol {self.tol:g} after {r.iterations} iterations (position "
            f"error {r.position_error:.3g} m{rot}). The target may be out of reach or behind a joint limit: try "
            f"another start q0,{more} a closer target, or raise_on_failure=False to get the closest "
            f"configuration found."
        )


__all__ += ["IKError"]


class ModelMismatchError(DescriptionError):
    """The model Pinocchio built (through urdfdom) disagrees with the description as mmdyn
    read and checked it: names the link or joint, the quantity and both values
    (``.element``, ``.quantity``, ``.file_value``, ``.model_value``)."""

    def __init__(self, message: str, *, element: str, quantity: str, file_value: Any, model_value: Any) -> None:
        self.element = element
        self.quantity = quantity
        self.file_value = file_value
        self.model_value = model_value
        super().__init__(message)


class DescriptionTooLargeError(DescriptionError):
    """A description over mmdyn's size limits (links, joints, movable joints, tree depth; see
    :mod:`mmdyn.description.urdf`), refused before Pinocchio builds it: names the count and
    the limit."""


class RobotArgumentError(InvalidArgumentError, TypeError):
    """A ``robot`` argument that is neither a built-in name nor a path (``123``, ``None``,
    ``b"diff"``, ``""``): says what was given and what to give."""


__all__ += ["ModelMismatchError", "DescriptionTooLargeError", "RobotArgumentError"]


class TransmissionError(DescriptionError):
    """A transmission mmdyn cannot model: an unknown type, a zero or non-numeric
    reduction, reductions that disagree with the ``<mimic>`` coupling of the joints they drive."""


class UnderactuatedError(MmdynError):
    """A robot whose actuators leave some reduced velocities undriven, given to a tracker,
    controller or MPC that needs every one driven (``actuators=``, ``allow_underactuated=True``)."""


__all__ += ["TransmissionError", "UnderactuatedError"]


class SingularInertiaError(DescriptionError):
    """A robot whose reduced inertia D̄ is singular or ill-conditioned at the neutral
    configuration because moving bodies carry (almost) no mass and inertia (a massless arm):
    names the joints and the fix (give the links an ``<inertial>``, or lock the joints)."""


__all__ += ["SingularInertiaError"]


class ModelInputError(DescriptionError, ValueError):
    """A Pinocchio model or RobotWrapper given to :func:`mmdyn.load` that mmdyn cannot take (a
    free-flyer or fixed root, a joint type outside a URDF's) or options that do not fit it."""


__all__ += ["ModelInputError"]
