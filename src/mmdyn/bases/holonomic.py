"""What the holonomic kinds (omni, mecanum, Swedish, planar) share: η_b = [ẋ, ẏ, θ̇]
(world frame, default) or [v_x, v_y, ω] (body frame), and their ``info``."""

from __future__ import annotations

from typing import Any

from .kind import BaseKind

__all__ = ["HolonomicKind"]


class HolonomicKind(BaseKind):
    """A base that moves in any planar direction; ``velocity_frame`` ``"world"`` or ``"body"``."""

    law = "holonomic"

    def __init__(self, *, velocity_frame: str | None = None, **options: Any) -> None:
        super().__init__(velocity_frame=velocity_frame, **options)

    def wheel_role(self, base_map: Any, joint: str) -> str:
        """An omniwheel, or a Swedish wheel with its roller angle."""
        angles = getattr(base_map, "roller_angles_deg", None)
        if angles is None:
            return "omniwheel, rollers at 90° (follows η)"
        gamma = dict(zip((w.joint for w in base_map.wheels), angles))[joint]
        return f"Swedish wheel, roller angle {gamma:g}° (follows η)"

    def describe(self, base_map: Any) -> dict[str, Any]:
        """The velocity frame, Ā (wheel force directions and lever arms), roller angles."""
        import numpy as np

        out: dict[str, Any] = {"velocity_frame": base_map.frame, "A_bar": np.round(base_map.A_bar, 12).tolist()}
        if hasattr(base_map, "roller_angles_deg"):
            out["roller_angles_deg"] = list(base_map.roller_angles_deg)
            if hasattr(base_map, "arrangement"):
                out["arrangement"] = base_map.arrangement
        return out
