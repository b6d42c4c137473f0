"""Mecanum bases: four mecanum wheels at the corners, in the X or the O arrangement."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

from ..exceptions import BaseDetectionError
from .holonomic import HolonomicKind
from .kind import register

if TYPE_CHECKING:
    from ..reduction.wheels import SwedishDrive

__all__ = ["Mecanum", "MecanumO"]


@register
class Mecanum(HolonomicKind):
    """Four mecanum wheels (rollers at ±45°) in the X arrangement; ``roller_angle_deg``,
    if given, is checked against the arrangement (and picks X or O)."""

    name = "mecanum"
    aliases: ClassVar[tuple[str, ...]] = ("mecanum_x",)
    summary = "4 mecanum wheels at the corners, X arrangement (rollers at ±45°); η_b as omni"
    order = 3
    name_hints: ClassVar[tuple[str, ...]] = ("mecanum",)
    hint_order = 0
    takes_roller_angles = True
    arrangement: ClassVar[str] = "X"

    def __init__(self, *, roller_angle_deg: float | Mapping[str, float] | None = None, **options: Any) -> None:
        super().__init__(roller_angle_deg=roller_angle_deg, **options)

    def _map(self, wheels: Sequence[Any], *, roller: Any, icr_offset: float | None, frame: str) -> SwedishDrive:
        from ..reduction.wheels import (  # (lazily: mmdyn --help stays light)
            SwedishDrive,
            check_mecanum_angles,
            mecanum_roller_angles,
        )

        arrangement = self.arrangement
        angles = mecanum_roller_angles(wheels, arrangement)
        if roller is not None:
            given = roller if isinstance(roller, Mapping) else {w.joint: float(roller) for w in wheels}
            missing = [w.joint for w in wheels if w.joint not in given]
            if missing:
                raise BaseDetectionError(f"roller_angle_deg gives no angle for wheel(s) {missing}")
            arrangement = check_mecanum_angles(wheels, given)
            angles = {w.joint: float(given[w.joint]) for w in wheels}
        drive = SwedishDrive(wheels, angles, frame=frame, kind="mecanum")
        drive.arrangement = arrangement  # type: ignore[attr-defined]  # (a mecanum drive's own)
        return drive


@register
class MecanumO(Mecanum):
    """Four mecanum wheels in the O arrangement."""

    name = "mecanum_o"
    aliases = ()
    summary = "4 mecanum wheels at the corners, O arrangement; η_b as omni"
    order = 4
    name_hints = ()
    arrangement = "O"
