r"""The omni paper's reference trajectory, eqs. (39)-(44), with exact derivatives.

.. math::

    \bar x &= 0.5\sin(\tfrac{2}{5}\pi t) + \sin(\tfrac{1}{20}\pi t), &
    \bar y &= -0.5\cos(\tfrac{2}{5}\pi t) - \cos(\tfrac{1}{20}\pi t), &
    \bar\phi &= \pi\sin(\tfrac{1}{20}\pi t), \\
    \bar q_1 &= \tfrac{\pi}{4}\sin(\tfrac{1}{20}\pi t), &
    \bar q_2 &= \tfrac{\pi}{3}\sin(\tfrac{1}{20}\pi t), &
    \bar q_3 &= \tfrac{\pi}{2}\sin(\tfrac{1}{20}\pi t)

(m, m, rad, rad, rad, rad; t in s).  ξ_d = [x̄, ȳ, φ̄, q̄1, q̄2, q̄3] is the paper's q,
world frame; with mmdyn's default omni η = [ẋ, ẏ, θ̇, q̇1, q̇2, q̇3] (world frame), η_d = ξ̇_d.
For a robot loaded with ``base_velocity="body"`` the sample's ``eta`` is the body-frame
twist R(θ_d)ᵀ[ẋ_d, ẏ_d] (the controller converts its world-frame law itself).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ...conventions import rotate_back
from ...exceptions import TrajectoryError
from ...trajectories import ReferenceSample
from ...trajectories.harmonic import Harmonic, HarmonicBank

__all__ = ["JointSpaceReference", "omni_paper_reference"]


class JointSpaceReference:
    """A reference given directly in the minimal coordinates ξ, one :class:`Harmonic` each.

    Args:
        signals: one signal per coordinate of ``robot.coordinates(q)`` (x, y, θ, joints).
        names: their names (for plots and errors).
        eta_frame: ``"world"`` (η_b = [ẋ, ẏ, θ̇], the default omni η) or ``"body"``
            (η_b = [v_x, v_y, ω]) — the frame of the sample's ``eta``.
    """

    def __init__(self, signals: Sequence[Harmonic], names: Sequence[str], eta_frame: str = "world") -> None:
        if len(signals) != len(names):
            raise TrajectoryError(f"{len(signals)} signals for {len(names)} names: give one name per signal")
        if eta_frame not in ("world", "body"):
            raise TrajectoryError(f"eta_frame must be 'world' or 'body', got {eta_frame!r}")
        self.signals = tuple(signals)
        self._bank = HarmonicBank(self.signals)
        self.names = tuple(names)
        self.eta_frame = eta_frame

    @property
    def n(self) -> int:
        """Number of signals (joints of the reference)."""
        return len(self.signals)

    def __call__(self, t: ArrayLike) -> ReferenceSample:
        t = np.asarray(t, dtype=float)
        q, qd, qdd = self._bank(t, 2)
        eta, eta_dot = qd, qdd
        if self.eta_frame == "body":
            th, w = q[..., 2], qd[..., 2]
            eta = qd.copy()
            eta_dot = qdd.copy()
            eta[..., 0], eta[..., 1] = rotate_back(th, qd[..., 0], qd[..., 1])
            # d/dt (R(θ)ᵀ ṗ) = R(θ)ᵀ p̈ + θ̇ (dR(θ)ᵀ/dθ) ṗ
            a0, a1 = rotate_back(th, qdd[..., 0], qdd[..., 1])
            eta_dot[..., 0], eta_dot[..., 1] = a0 + w * eta[..., 1], a1 - w * eta[..., 0]
        return ReferenceSample(t=t, q=q, qdot=qd, qddot=qdd, eta=eta, eta_dot=eta_dot)


def omni_paper_reference(eta_frame: str = "world") -> JointSpaceReference:
    """Eqs. (39)-(44) of the omni paper (see the module docstring)."""
    w_fast, w_slow = 2 * np.pi / 5, np.pi / 20
    signals = (
        Harmonic.sin(0.5, w_fast) + Harmonic.sin(1.0, w_slow),  # (39) x̄
        Harmonic.cos(-0.5, w_fast) + Harmonic.cos(-1.0, w_slow),  # (40) ȳ
        Harmonic.sin(np.pi, w_slow),  # (41) φ̄
        Harmonic.sin(np.pi / 4, w_slow),  # (42) q̄1
        Harmonic.sin(np.pi / 3, w_slow),  # (43) q̄2
        Harmonic.sin(np.pi / 2, w_slow),  # (44) q̄3
    )
    return JointSpaceReference(signals, ("x", "y", "theta", "q1", "q2", "q3"), eta_frame=eta_frame)
