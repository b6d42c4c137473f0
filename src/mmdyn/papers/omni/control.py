r"""The omni paper's computed-torque law (33) and its closed loop (34).

With ξ = [x, y, φ, q1, q2, q3] (the paper's q: world-frame base pose, arm angles), the
errors ``e = ξ_d - ξ`` (heading error wrapped to (-π, π]), ``ė = ξ̇_d - ξ̇`` and

.. math:: v_\xi = \ddot\xi_d + K_p e + K_d \dot e ,

the law (33) — garbled in the OCR — is the computed torque that gives ``ξ̈ = v_ξ``:

.. math:: \tau = P^{-1}\left(\bar D\, a + \bar C\eta + \bar G\right),
          \quad a = v_\xi \ \text{(world-frame η)}.

With an exact model the closed loop is exactly the linear system (34),
``ż = A z``, ``z = [e; ė]`` (note: the paper's z = χ_d - χ is this), ``A = [[0, I], [-K_p,
-K_d]]``, whatever the robot's coupled dynamics.  For a robot loaded with
``base_velocity="body"`` (η_b = [v_x, v_y, ω]), ``a`` is converted:
``a_b = R(θ)ᵀ v_ξ,b + θ̇ (dR(θ)ᵀ/dθ) ξ̇_b``, so the same linear closed loop holds in ξ.

Gains (Table I): ``k_p = 1.5791``, ``k_d = 2.5133`` for every coordinate:
ω_n = √k_p = 1.2566 rad/s (= 2π/5, the fast reference frequency) and ζ = k_d/(2√k_p) =
1.00002, critically damped to four digits (real poles -1.248 and -1.265 1/s).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ...control import Controller, HolonomicComputedTorque, Model, check_gains
from ...exceptions import DimensionError, RobotMismatchError

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from ...robot import MobileManipulator
    from ...trajectories import ReferenceSample

__all__ = ["OmniGains", "OmniComputedTorque", "closed_loop_matrix"]


#: Table I's gains.
PAPER_KP = 1.5791
PAPER_KD = 2.5133


@dataclass(frozen=True)
class OmniGains:
    """``kp`` (1/s²) and ``kd`` (1/s) per coordinate of ξ; all must be > 0."""

    kp: np.ndarray
    kd: np.ndarray

    def __init__(self, kp: ArrayLike = PAPER_KP, kd: ArrayLike = PAPER_KD, n: int = 6) -> None:
        object.__setattr__(self, "kp", check_gains(kp, n, "omni gains k_p"))
        object.__setattr__(self, "kd", check_gains(kd, n, "omni gains k_d"))

    @classmethod
    def paper(cls) -> OmniGains:
        """Table I: k_p = 1.5791, k_d = 2.5133 for all six coordinates."""
        return cls(PAPER_KP, PAPER_KD)


def closed_loop_matrix(gains: OmniGains) -> np.ndarray:
    """A of (34): ż = A z with z = [e; ė] (12×12 for the omni robot)."""
    n = gains.kp.size
    return np.block([[np.zeros((n, n)), np.eye(n)], [-np.diag(gains.kp), -np.diag(gains.kd)]])


class OmniComputedTorque(HolonomicComputedTorque):
    """Omni computed-torque law (33): :class:`~.generic.HolonomicComputedTorque` on the omni
    base with the paper's gains, run through the compiled law (its plain reference is the
    inherited :meth:`reference_acceleration`).

    Args:
        robot: the omni robot (its ``coordinates(q)`` give ξ; η world or body frame).
        reference: ``ref(t) -> ReferenceSample`` with ``q``, ``qdot``, ``qddot`` = ξ_d, ξ̇_d, ξ̈_d
            (world frame), e.g. :func:`mmdyn.papers.omni.omni_paper_reference`.
        gains: :class:`OmniGains` (default: Table I).
        model: the controller's model (default: the robot); limits: saturation (N·m).
    """

    def __init__(
        self,
        robot: MobileManipulator,
        reference: Callable[..., ReferenceSample],
        *,
        gains: OmniGains | None = None,
        model: Model | None = None,
        limits: Sequence[float] | float | None = None,
    ) -> None:
        n = len(robot.independent_joints) + 3
        self.gains = gains if gains is not None else OmniGains(n=n)
        if self.gains.kp.size != n:
            raise DimensionError(
                f"gains are for {self.gains.kp.size} coordinates, the robot has {n}: give OmniGains(kp, kd, n={n})"
            )
        if robot.base_kind != "omni":
            raise RobotMismatchError(
                f"OmniComputedTorque needs an omni base, {robot.name} has a {robot.base_kind} "
                f"base (HolonomicComputedTorque takes any holonomic base)"
            )
        super().__init__(robot, reference, kp=self.gains.kp, kd=self.gains.kd, model=model, limits=limits)

    acceleration = Controller.acceleration  # the compiled law, also in the general loop (as before)
