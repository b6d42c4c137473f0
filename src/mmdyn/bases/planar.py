"""A base without wheels: the planar joint driven by body-frame forces and a yaw torque."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from .holonomic import HolonomicKind
from .kind import register

if TYPE_CHECKING:
    from ..reduction.wheels import PlanarBase

__all__ = ["Planar"]


@register
class Planar(HolonomicKind):
    """No wheels: (F_x, F_y, τ_z) in the base frame are its first three actuators."""

    name = "planar"
    summary = "no wheels: body-frame forces and yaw torque drive the planar base; η_b as omni"
    order = 6
    wheeled = False
    base_actuators = ("base_force_x", "base_force_y", "base_torque_z")  # PlanarBase.ACTUATORS (tested equal)

    def _map(self, wheels: Sequence[Any], *, roller: Any, icr_offset: float | None, frame: str) -> PlanarBase:
        from ..reduction.wheels import PlanarBase  # (lazily: mmdyn --help stays light)

        return PlanarBase(frame=frame)

    def describe(self, base_map: Any) -> dict[str, Any]:
        """As the holonomic kinds, and how the planar joint is actuated."""
        out = super().describe(base_map)
        out["actuation"] = "body-frame force (F_x, F_y) and yaw torque τ_z: " + ", ".join(base_map.ACTUATORS)
        return out
