"""The skid-steered base: 2k ≥ 4 standard wheels on parallel axles (ICR model); η_b = [v, ω]."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from .kind import BaseKind, register

if TYPE_CHECKING:
    from ..reduction.wheels import SkidSteer

__all__ = ["Skid"]


@register
class Skid(BaseKind):
    """Same-side wheels turning together, the instantaneous centre of rotation at
    ``icr_offset`` (m, forward of the wheels' centroid; default 0): Kozłowski–Pazderski."""

    name = "skid"
    aliases = ("skid_steer",)
    summary = "2k ≥ 4 standard wheels on parallel axles, same-side wheels turn together (ICR model); η_b = [v, ω]"
    order = 1
    law = "leader-follower"
    takes_icr_offset = True
    #: the wheels slip sideways when the base turns: the tyres' friction does work, which
    #: the reduced model does not see (identification refuses the base)
    workless_constraints = False

    def __init__(self, *, icr_offset: float | None = None, **options: Any) -> None:
        super().__init__(icr_offset=icr_offset, **options)

    def _map(self, wheels: Sequence[Any], *, roller: Any, icr_offset: float | None, frame: str) -> SkidSteer:
        from ..reduction.wheels import SkidSteer  # (lazily: mmdyn --help stays light)

        return SkidSteer(wheels, icr_offset=0.0 if icr_offset is None else icr_offset)

    def wheel_role(self, base_map: Any, joint: str) -> str:
        """A skid-steer wheel and its side."""
        side = "left" if joint in base_map.left else "right"
        return f"skid-steer wheel, {side} side (follows η; slips sideways, ICR model)"

    def describe(self, base_map: Any) -> dict[str, Any]:
        """The half track, the ICR offset and the slip model."""
        return {
            "half_track_m": base_map.half_track,
            "icr_offset_m": base_map.icr_offset,
            "model": (
                "Kozłowski–Pazderski ICR: no longitudinal slip; the base point "
                f"{base_map.icr_line:.6g} m ahead of the origin has no lateral velocity"
            ),
        }
