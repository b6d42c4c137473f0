"""A base of N ≥ 3 Swedish wheels with stated roller angles."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from ..exceptions import BaseDetectionError
from .holonomic import HolonomicKind
from .kind import register

if TYPE_CHECKING:
    from ..reduction.wheels import SwedishDrive

__all__ = ["Swedish"]


@register
class Swedish(HolonomicKind):
    """N ≥ 3 Swedish wheels; ``roller_angle_deg`` (one angle, or ``{joint: degrees}``) is needed."""

    name = "swedish"
    summary = "N ≥ 3 Swedish wheels with roller angles roller_angle_deg=...; η_b as omni"
    order = 5
    takes_roller_angles = True

    def __init__(self, *, roller_angle_deg: float | Mapping[str, float] | None = None, **options: Any) -> None:
        super().__init__(roller_angle_deg=roller_angle_deg, **options)

    def _map(self, wheels: Sequence[Any], *, roller: Any, icr_offset: float | None, frame: str) -> SwedishDrive:
        from ..reduction.wheels import SwedishDrive  # (lazily: mmdyn --help stays light)

        if roller is None:
            raise BaseDetectionError(
                "base='swedish' needs the wheels' roller angles: pass roller_angle_deg=<degrees> (one number, or "
                "{joint: degrees}; --roller-angle-deg on the command line), e.g. 90 for omniwheels, ±45 for mecanum"
            )
        return SwedishDrive(wheels, roller, frame=frame)
