r"""The diff paper's control law (14)-(18) with leader-follower errors (12)-(13).

With ξ = [x, y, θ, φ1, φ2] and η = [v, θ̇, φ̇1, φ̇2] (world frame; mmdyn's diff η):

* (12) ``e = [x_d - x, y_d - y, θ_d - θ]`` (e_θ wrapped to (-π, π]);
* (13) ``e_r = R(θ)ᵀ e``: the world position error seen from the robot,
  ``e_rx = cos θ e_x + sin θ e_y``, ``e_ry = -sin θ e_x + cos θ e_y`` (the printed (13)
  has the transposed rotation; this one is what the error dynamics (21) need);
* ``e_η = η_d - η``, ``e_φi = φ_id - φ_i``;
* ``u1 = k1 e_rx``, ``u2 = k2 v_d (sin e_θ / e_θ) e_ry + k3 e_θ``;
* (14)-(18): ``τ_red = P⁻¹ D̄ [D̄⁻¹C̄η + η̇_d + K_p e_η + (u1, u2, k4 e_φ1, k5 e_φ2) + D̄⁻¹Ḡ]``,
  i.e. computed torque with ``a = η̇_d + K_p e_η + (u1, u2, k4 e_φ1, k5 e_φ2)``;

so that, with an exact model, the closed loop is (19)
``ė_η + K_p e_η + (u1, u2, k4 e_φ1, k5 e_φ2) = 0`` and the arm errors obey the linear
(24)-(25) ``ë_φi + k_p,i+2 ė_φi + k_{i+3} e_φi = 0`` (the paper prints ė for ë in (24)).

Stability conditions (30)-(31) along a run: :func:`stability_conditions`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ...control import ArmLeaderFollower, Controller, Model, check_gains
from ...exceptions import GainError, InvalidArgumentError, RobotMismatchError

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from ...robot import MobileManipulator
    from ...trajectories import ReferenceSample

__all__ = [
    "DiffGains",
    "DiffLeaderFollower",
    "stability_conditions",
    "StabilityConditions",
    "PAPER_DIFF_GAINS",
]


@dataclass(frozen=True)
class DiffGains:
    """``kp = [k_p1, k_p2, k_p3, k_p4]`` (1/s) and ``k = [k1, k2, k3, k4, k5]``; all > 0.

    Units: k_p1..k_p4 1/s; k1, k3, k4, k5 1/s²; k2 1/(m²·s) (it multiplies v_d e_ry).
    """

    kp: np.ndarray
    k: np.ndarray

    def __init__(self, kp: ArrayLike, k: ArrayLike) -> None:
        object.__setattr__(self, "kp", check_gains(kp, 4, "diff gains K_p = diag(k_p1..k_p4)"))
        object.__setattr__(self, "k", check_gains(k, 5, "diff gains k1..k5"))

    @classmethod
    def paper(cls, trajectory: str) -> DiffGains:
        """Table 2 (circle), 3 (lemniscate) or 4 (Lissajous)."""
        try:
            return PAPER_DIFF_GAINS[trajectory]
        except KeyError:
            raise InvalidArgumentError(
                f"no paper gains for {trajectory!r}; Tables 2-4 give {', '.join(PAPER_DIFF_GAINS)}"
            ) from None


#: Tables 2, 3, 4 of the diff paper.
PAPER_DIFF_GAINS = {
    "circle": DiffGains([50, 50, 50, 50], [50, 50, 200, 400, 400]),  # Table 2
    "lemniscate": DiffGains([70, 70, 70, 70], [50, 50, 200, 700, 700]),  # Table 3
    "lissajous": DiffGains([70, 70, 70, 70], [50, 50, 200, 50, 50]),  # Table 4
}


def _sinc(x: ArrayLike) -> np.ndarray:
    """sin(x)/x with sinc(0) = 1."""
    return np.sinc(np.asarray(x, dtype=float) / np.pi)


class DiffLeaderFollower(ArmLeaderFollower):
    """The diff paper's law (14): :class:`~.generic.ArmLeaderFollower` on the diff robot with
    the paper's gains (arm gains k4, k5 on e_φ, k_p3, k_p4 on ė_φ), run through the compiled
    law (its plain reference is the inherited :meth:`reference_acceleration`).

    Args:
        robot: the diff robot (η = [v, ω, φ̇1, φ̇2]).
        reference: a :class:`mmdyn.papers.diff.DiffReference` (or anything giving ``q``,
            ``eta``, ``eta_dot`` in those coordinates).
        gains: :class:`DiffGains` (Tables 2-4 via ``DiffGains.paper(name)``).
        model: the controller's model (default: the robot); limits: saturation (N·m).
    """

    def __init__(
        self,
        robot: MobileManipulator,
        reference: Callable[..., ReferenceSample],
        gains: DiffGains,
        *,
        model: Model | None = None,
        limits: Sequence[float] | float | None = None,
    ) -> None:
        if robot.base_kind != "differential" or robot.n_eta != 4:
            raise RobotMismatchError(
                f"DiffLeaderFollower needs a differential base with a 2-joint arm (η = [v, ω, φ̇1, φ̇2]); "
                f"{robot.name} has a {robot.base_kind} base and η = {list(robot.eta_names)}"
            )
        if not isinstance(gains, DiffGains):
            raise GainError(f"gains must be a DiffGains (e.g. DiffGains.paper('circle')), got {type(gains).__name__}")
        self.gains = gains
        super().__init__(robot, reference, base_kp=gains.kp[:2], base_k=gains.k[:3], arm_kp=gains.k[3:],
                         arm_kd=gains.kp[2:], model=model, limits=limits)  # fmt: skip

    acceleration = Controller.acceleration  # the compiled law, also in the general loop (as before)


@dataclass(frozen=True)
class StabilityConditions:
    """Conditions (30)-(31) along a run (arrays over time).

    * ``c30 = k2 |v_d| - k_p2 - k_p1`` (must be < 0);
    * ``bound31 = 3 k1 |v_d| / (k_p1 + k_p2 - k2 |v_d|)`` and ``norm_e_gamma = ‖e_Γ‖`` (text's
      (31): ‖e_Γ‖ ≤ bound, with η_1d = v_d);
    * ``bound31_caption = 3 k1 ‖η_d‖ / (…)`` and ``norm_e_r = ‖e_r‖`` (the variant in the
      captions of Figs. 11, 18, 25).

    Where (30) fails the bounds are undefined (NaN).
    """

    c30: np.ndarray
    bound31: np.ndarray
    norm_e_gamma: np.ndarray
    bound31_caption: np.ndarray
    norm_e_r: np.ndarray

    @property
    def holds30(self) -> np.ndarray:
        """(30) holds: ``c30 < 0``."""
        return self.c30 < 0

    @property
    def holds31(self) -> np.ndarray:
        """(30) holds and ‖e_Γ‖ ≤ bound (31)."""
        return self.holds30 & (self.norm_e_gamma <= self.bound31)

    @property
    def holds31_caption(self) -> np.ndarray:
        """(30) holds and ‖e_r‖ ≤ the captions' bound."""
        return self.holds30 & (self.norm_e_r <= self.bound31_caption)


def stability_conditions(gains: DiffGains, eta_d: ArrayLike, e_gamma: ArrayLike, e_r: ArrayLike) -> StabilityConditions:
    """(30), (31) from η_d (N, 4), e_Γ (N, 9) and e_r (N, 3) along a run."""
    kp1, kp2 = gains.kp[0], gains.kp[1]
    k1, k2 = gains.k[0], gains.k[1]
    vd = np.abs(np.asarray(eta_d)[..., 0])
    c30 = k2 * vd - kp2 - kp1
    den = -c30
    with np.errstate(divide="ignore", invalid="ignore"):
        b = np.where(den > 0, 3 * k1 * vd / den, np.nan)
        bc = np.where(den > 0, 3 * k1 * np.linalg.norm(eta_d, axis=-1) / den, np.nan)
    return StabilityConditions(c30, b, np.linalg.norm(e_gamma, axis=-1), bc, np.linalg.norm(e_r, axis=-1))
