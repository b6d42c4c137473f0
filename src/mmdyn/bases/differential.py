"""The differential (2,0) base: two coaxial standard wheels; η_b = [v, ω]."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from .kind import BaseKind, register

if TYPE_CHECKING:
    from ..reduction.wheels import DifferentialDrive

__all__ = ["Differential"]


@register
class Differential(BaseKind):
    """Two coaxial standard wheels (Campion's (2,0)): forward speed and yaw rate."""

    name = "differential"
    aliases = ("diff",)
    summary = "two coaxial standard wheels; η_b = [v, ω]"
    order = 0
    law = "leader-follower"
    wheel_count = 2

    def _map(self, wheels: Sequence[Any], *, roller: Any, icr_offset: float | None, frame: str) -> DifferentialDrive:
        from ..reduction.wheels import DifferentialDrive  # (lazily: mmdyn --help stays light)

        return DifferentialDrive(wheels)

    def describe(self, base_map: Any) -> dict[str, Any]:
        """The half track (m)."""
        return {"half_track_m": base_map.half_track}
