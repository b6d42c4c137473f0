"""How a robot is loaded, as one object: :class:`LoadOptions`.

``mmdyn.load(robot, options)`` takes a :class:`LoadOptions`; keyword arguments given to
``load`` override its fields (``mmdyn.load("tiago", casters="lock")``), so both spellings
mean the same and new options join this class, not ``load``'s signature.  A field left at
its default means "not given": a built-in robot's own defaults
(:func:`mmdyn.description.robots.builtin_defaults`) fill those.

The fields, by what they decide:

* the description: ``params`` (built-in diff/omni parameter file or overrides),
  ``strict_inertia``, ``allow_nonphysical``, ``trusted``, ``package_dirs``; a xacro's
  ``xacro_args``, ``xacro_env`` and ``stub_packages``
  (:func:`mmdyn.description.describe`);
* the base: ``base`` (a kind's name or a :class:`mmdyn.bases.BaseKind` with its options),
  ``wheel_joints``, ``wheel_radius``, ``base_velocity``, ``roller_angle_deg``, ``icr_offset``;
* joints: ``lock_joints``, ``suspension``, ``suspension_stiffness``, ``suspension_damping``,
  ``casters``, ``couplings``;
* actuation (:mod:`mmdyn.actuation`): ``actuators`` (joint names or ``"all"``),
  ``armature`` (None/True: the description's ``n² J``; False: none; a number or
  ``{joint: value}``), ``joint_damping``/``joint_friction`` (the joints' ``<dynamics>``; None:
  on for a user's description, off for the built-in robots), ``allow_underactuated``;
* presentation: ``ee_frame``;
* a Pinocchio model given to ``load`` (:mod:`mmdyn.description.frommodel`): its
  ``visual_model`` and ``collision_model``; ``transmissions`` (``{actuator: {joint:
  reduction}}``, what a bare model lacks; for a file, it replaces the description's) and
  ``joint_order`` (the joints' order in η and the default τ: a file's is its document order),
  ``mimic`` (a model's ``<mimic>`` joints: ``{joint: (primary, multiplier, offset)}``).

Each field's meaning is documented on :func:`mmdyn.load`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .exceptions import InvalidArgumentError

if TYPE_CHECKING:
    from .bases import BaseKind

__all__ = ["LoadOptions", "DESCRIPTION_FIELDS", "INPUT_FIELDS"]

#: the fields that decide the description (:func:`mmdyn.description.describe`); the others
#: decide how the robot is assembled from it
DESCRIPTION_FIELDS = (
    "params",
    "strict_inertia",
    "trusted",
    "allow_nonphysical",
    "package_dirs",
    "xacro_args",
    "xacro_env",
    "stub_packages",
)

#: the fields :func:`mmdyn.load` itself applies (the geometry of a Pinocchio model given to it,
#: the transmissions): neither the description's nor the assembly's
INPUT_FIELDS = ("visual_model", "collision_model", "transmissions", "joint_order", "mimic")


@dataclass(frozen=True)
class LoadOptions:
    """Every option of :func:`mmdyn.load` (see there for each one's meaning)."""

    params: str | Path | Mapping[str, Any] | None = None
    base: str | BaseKind | None = None
    wheel_joints: Sequence[str] | None = None
    wheel_radius: float | Mapping[str, float] | None = None
    base_velocity: str | None = None
    couplings: Mapping[str, Mapping[str, float]] | None = None
    actuators: Sequence[str] | str | None = None
    strict_inertia: bool | None = None
    trusted: bool = False
    allow_nonphysical: Mapping[str, str] | None = None
    package_dirs: Sequence[str | Path] | None = None
    roller_angle_deg: float | Mapping[str, float] | None = None
    icr_offset: float | None = None
    lock_joints: Mapping[str, float] | None = None
    suspension: str | None = None
    casters: str | None = None
    ee_frame: str | None = None
    suspension_stiffness: float | Mapping[str, float] | None = None
    suspension_damping: float | Mapping[str, float] | None = None
    xacro_args: Mapping[str, str] | None = None
    xacro_env: Mapping[str, str] | None = None
    stub_packages: Sequence[str] | None = None
    armature: bool | float | Mapping[str, float] | None = None
    joint_damping: bool | None = None
    joint_friction: bool | None = None
    allow_underactuated: bool = False
    visual_model: Any = None
    collision_model: Any = None
    transmissions: Mapping[str, Mapping[str, float]] | None = None
    joint_order: Sequence[str] | None = None
    mimic: Mapping[str, tuple[str, float, float]] | None = None

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The option names, in their order."""
        return tuple(f.name for f in fields(cls))

    def replace(self, **changes: Any) -> LoadOptions:
        """A copy with ``changes``; an unknown name is an :class:`InvalidArgumentError` that
        lists the options (and the closest one)."""
        unknown = [k for k in changes if k not in self.names()]
        if unknown:
            import difflib

            close = difflib.get_close_matches(unknown[0], self.names(), n=1)
            hint = f" Did you mean {close[0]!r}?" if close else ""
            raise InvalidArgumentError(
                f"mmdyn.load has no option {unknown[0]!r}.{hint} Its options: {', '.join(self.names())}"
            )
        return dataclasses.replace(self, **changes)

    def with_defaults(self, defaults: Mapping[str, Any]) -> LoadOptions:
        """A copy with the fields still at None taken from ``defaults`` (a built-in's own)."""
        fill = {k: v for k, v in defaults.items() if getattr(self, k) is None}
        return self.replace(**fill) if fill else self

    def description_options(self) -> dict[str, Any]:
        """The keyword arguments of :func:`mmdyn.description.describe`."""
        return {k: getattr(self, k) for k in DESCRIPTION_FIELDS}

    def assembly_options(self) -> dict[str, Any]:
        """The keyword arguments of the robot's assembly (every field but the description's),
        with the documented defaults for suspension (``"lock"``) and casters (``"rolling"``)."""
        skip = DESCRIPTION_FIELDS + INPUT_FIELDS
        out = {k: getattr(self, k) for k in self.names() if k not in skip}
        out["suspension"] = out["suspension"] or "lock"
        out["casters"] = out["casters"] or "rolling"
        return out
