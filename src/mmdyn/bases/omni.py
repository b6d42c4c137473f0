"""The omnidirectional base: N ≥ 3 omniwheels (Swedish wheels, rollers at 90°)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from .holonomic import HolonomicKind
from .kind import register

if TYPE_CHECKING:
    from ..reduction.wheels import OmniDrive

__all__ = ["Omni"]


@register
class Omni(HolonomicKind):
    """N ≥ 3 omniwheels; three wheels are an omni base by default."""

    name = "omni"
    aliases = ("omnidirectional",)
    summary = "N ≥ 3 omniwheels (Swedish, rollers at 90°); η_b = [ẋ, ẏ, θ̇] (or body frame)"
    order = 2
    wheel_count = 3
    name_hints = ("omni",)
    hint_order = 1

    def _map(self, wheels: Sequence[Any], *, roller: Any, icr_offset: float | None, frame: str) -> OmniDrive:
        from ..reduction.wheels import OmniDrive  # (lazily: mmdyn --help stays light)

        return OmniDrive(wheels, frame=frame)
