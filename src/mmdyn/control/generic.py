r"""The papers' laws for any robot of their kind (numpy references; compiled twins in
:mod:`mmdyn.fast.laws` run the compiled closed loop).

The papers' packages (:mod:`mmdyn.papers.omni.control`, :mod:`mmdyn.papers.diff.control`)
hold their controllers for the papers' robots (a 3-joint arm on an omni base; a 2-joint arm
on a (2,0) base) with the papers' gain tables; they run
the same two compiled kernels as this module, which states the laws for any base of the
kind and any number of arm joints:

* :class:`HolonomicComputedTorque` — the omni paper's (33) on any holonomic base
  (``omni``, ``swedish``, ``mecanum``, ``mecanum_o``, ``planar``): with ξ = [x, y, θ, arm…],
  ``e = ξ_d - ξ`` (heading wrapped), ``ė = ξ̇_d - ξ̇`` and
  ``v = ξ̈_d + k_d ė + k_p e`` per coordinate, τ solves ``P τ = D̄ a + C̄η + Ḡ`` with
  ``a = v`` (world-frame η; body-frame η: ``a_b = R(θ)ᵀ v_b + θ̇ (dR(θ)ᵀ/dθ) ξ̇_b``).  P
  square: solved; P wide (more actuators than η, e.g. 4 mecanum wheels for 3 base rates):
  the minimum-norm least-squares torque (:func:`~.base.computed_torque`), exact while P has
  full row rank; otherwise a clear error.
* :class:`ArmLeaderFollower` — the diff paper's (14)-(18) on any ``differential`` or
  ``skid`` base with η = [v, ω, arm…]: the base terms exactly as the paper's
  (``u1 = k1 e_rx``, ``u2 = k2 v_d sinc(e_θ) e_ry + k3 e_θ``, ``K_p`` on e_v, e_ω), and each
  arm joint j its own pair ``(arm_kp[j], arm_kd[j])`` in the place of the paper's
  ``(k4, k_p3)``: ``a_j = φ̈_jd + arm_kd[j] ė_φj + arm_kp[j] e_φj``.

With an exact model both closed loops are those of the papers: (34) for the holonomic law,
(19)/(24)-(25) for the leader-follower (one linear second-order loop per arm joint).

References: :func:`holonomic_reference` and :func:`leader_follower_reference` build a
:class:`~mmdyn.trajectories.ReferenceSample` source from a planar base path and one
:class:`~mmdyn.trajectories.Harmonic` per arm joint.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .. import bases
from ..conventions import rotate_back
from ..exceptions import MmdynError
from ..fast import holonomic_law, leader_follower_law
from ..trajectories.harmonic import Harmonic
from ..trajectories.planar import PlanarPath, heading
from ..trajectories.sample import ReferenceSample
from .base import Controller, Model, check_gains, computed_torque
from .laws import holonomic_acceleration, holonomic_errors, leader_follower_acceleration, leader_follower_errors
from .laws import world_rates as _world_rates

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = [
    "HOLONOMIC_KINDS",
    "LEADER_FOLLOWER_KINDS",
    "HolonomicComputedTorque",
    "ArmLeaderFollower",
    "holonomic_reference",
    "leader_follower_reference",
    "input_map_rank",
]

#: base kinds the holonomic computed torque applies to / the leader-follower law applies to
#: (each kind's ``law``, :mod:`mmdyn.bases`)
HOLONOMIC_KINDS = bases.HOLONOMIC_KINDS
LEADER_FOLLOWER_KINDS = bases.LEADER_FOLLOWER_KINDS


def input_map_rank(robot: MobileManipulator, q: np.ndarray | None = None) -> tuple[tuple[int, int], int]:
    """(shape of P = SᵀB, its rank) at ``q`` (default: neutral): full row rank = every η actuated."""
    q = robot.neutral() if q is None else q
    P = np.asarray(robot.reduced(q, robot.zero_velocity(), coriolis_matrix=False).P, dtype=float)
    return P.shape, int(np.linalg.matrix_rank(P))


class _HarmonicArm:
    """Arm references: one Harmonic per arm joint (in ``robot.independent_joints`` order)."""

    def __init__(self, arm: Sequence[Harmonic], n: int) -> None:
        arm = tuple(arm)
        if len(arm) != n:
            raise MmdynError(f"arm references: need one Harmonic per independent joint ({n}), got {len(arm)}")
        self.arm = arm

    def eval(self, t: ArrayLike, order: int) -> np.ndarray:
        """The arm joints' ``order``-th derivatives at ``t`` (shape ``t.shape + (n_arm,)``)."""
        t = np.asarray(t, dtype=float)
        if not self.arm:
            return np.zeros(t.shape + (0,))
        return np.stack([h(t, order) * np.ones_like(t) for h in self.arm], axis=-1)


class holonomic_reference:  # noqa: N801 - a callable reference, named like the other builders
    """ξ_d(t) = [x_d, y_d, θ_d, arm…] for a holonomic base: ``path`` for (x, y), the Harmonic
    ``theta`` for the heading (default: constant 0), ``arm`` one Harmonic per joint.

    ``eta_frame``: ``"world"`` (η_d = ξ̇_d) or ``"body"`` (η_d,b = R(θ_d)ᵀ ξ̇_d,b).
    """

    def __init__(
        self, path: PlanarPath, arm: Sequence[Harmonic], *, theta: Harmonic | None = None, eta_frame: str = "world"
    ) -> None:
        self.path = path
        self.theta = Harmonic.constant(0.0) if theta is None else theta
        self._arm = _HarmonicArm(arm, len(tuple(arm)))
        self.eta_frame = eta_frame

    def __call__(self, t: ArrayLike) -> ReferenceSample:
        """The reference at ``t`` (s; a time or an array of times)."""
        t = np.asarray(t, dtype=float)
        p = self.path.derivatives(t, 2)
        cols = []
        for k in range(3):
            th = self.theta(t, k) * np.ones_like(t)
            cols.append(np.concatenate([p[k], th[..., None], self._arm.eval(t, k)], axis=-1))
        q, qd, qdd = cols
        eta, eta_dot = qd.copy(), qdd.copy()
        if self.eta_frame == "body":  # η_b = R(θ)ᵀ ξ̇, η̇_b = R(θ)ᵀ ξ̈ + θ̇ (dR(θ)ᵀ/dθ) ξ̇
            th, w = q[..., 2], qd[..., 2]
            eta[..., 0], eta[..., 1] = rotate_back(th, qd[..., 0], qd[..., 1])
            a0, a1 = rotate_back(th, qdd[..., 0], qdd[..., 1])
            eta_dot[..., 0], eta_dot[..., 1] = a0 + w * eta[..., 1], a1 - w * eta[..., 0]
        return ReferenceSample(t, q, qd, qdd, eta, eta_dot)


class leader_follower_reference:  # noqa: N801
    """q_d = [x_d, y_d, θ_d, arm…], η_d = [v_d, θ̇_d, arm rates…] and η̇_d for a differential
    or skid base following ``path`` (heading from the path, :func:`~mmdyn.trajectories.heading`)
    with one Harmonic per arm joint."""

    def __init__(self, path: PlanarPath, arm: Sequence[Harmonic]) -> None:
        self.path = path
        self._arm = _HarmonicArm(arm, len(tuple(arm)))

    def __call__(self, t: ArrayLike) -> ReferenceSample:
        """The reference at ``t`` (s; a time or an array of times)."""
        t = np.asarray(t, dtype=float)
        p = self.path.derivatives(t, 2)
        h = heading(self.path, t)
        a = [self._arm.eval(t, k) for k in range(3)]
        q = np.concatenate([p[0], np.asarray(h.theta)[..., None], a[0]], axis=-1)
        qd = np.concatenate([p[1], np.asarray(h.theta_dot)[..., None], a[1]], axis=-1)
        qdd = np.concatenate([p[2], np.asarray(h.theta_ddot)[..., None], a[2]], axis=-1)
        eta = np.concatenate([np.stack([h.v, h.theta_dot], axis=-1), a[1]], axis=-1)
        eta_dot = np.concatenate([np.stack([h.v_dot, h.theta_ddot], axis=-1), a[2]], axis=-1)
        return ReferenceSample(t, q, qd, qdd, eta, eta_dot)


class HolonomicComputedTorque(Controller):
    """The omni paper's computed torque (33) on any holonomic base with any arm.

    Args:
        robot: a robot with a base in :data:`HOLONOMIC_KINDS` (η world or body frame).
        reference: ``ref(t)`` giving ``q``, ``qdot``, ``qddot`` = ξ_d, ξ̇_d, ξ̈_d (world frame),
            e.g. :class:`holonomic_reference`.
        kp, kd: gains per coordinate of ξ (one value for all, or n_η values; > 0).
        model: the controller's model (default: the robot); limits: saturation (N·m).
    """

    def __init__(
        self,
        robot: MobileManipulator,
        reference: Callable[..., ReferenceSample],
        *,
        kp: ArrayLike = 1.5791,
        kd: ArrayLike = 2.5133,
        model: Model | None = None,
        limits: Sequence[float] | float | None = None,
    ) -> None:
        super().__init__(robot, model=model, limits=limits)
        if robot.base_type.law != "holonomic":
            raise MmdynError(
                f"HolonomicComputedTorque needs a holonomic base ({', '.join(HOLONOMIC_KINDS)}); {robot.name} has a "
                f"{robot.base_kind} base: use ArmLeaderFollower for differential and skid bases"
            )
        n = robot.n_eta
        self.kp = check_gains(kp, n, "holonomic gains k_p")
        self.kd = check_gains(kd, n, "holonomic gains k_d")
        self.reference = reference
        self.body = getattr(robot.base_map, "frame", "world") == "body"
        idx, cont = self.coordinate_layout
        self.law_params = (np.concatenate([self.kp, self.kd]),
                           np.concatenate([[int(self.body)], idx, cont]).astype(np.int64))  # fmt: skip
        if idx.shape[0] != n:  # ξ and η not one-to-one (should not happen on these bases): numpy law only
            self.law_kernel = None

    #: the law, compiled (:func:`~mmdyn.fast.laws.holonomic_law`, the compiled closed loop's
    #: law 0); :meth:`reference_acceleration` is its plain reference, run by the general loop
    law_kernel: Any = staticmethod(holonomic_law)
    law_fields = ("q", "qdot", "qddot")

    def world_rates(self, xi: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """ξ̇ from η (η itself for world-frame η; :func:`.laws.world_rates`)."""
        return _world_rates(xi, eta, body=self.body)

    def errors(self, t: float, q: np.ndarray, eta: np.ndarray) -> dict[str, np.ndarray]:
        """``e = ξ_d - ξ`` (heading wrapped), ``ė = ξ̇_d - ξ̇`` (:func:`.laws.holonomic_errors`)."""
        rq, rqd = self.ref_fields(t, ("q", "qdot"))
        return holonomic_errors(self.robot.coordinates(q, check=False), eta, rq, rqd, body=self.body)

    def reference_acceleration(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """a = ξ̈_d + k_d ė + k_p e (world frame; converted for body-frame η) by
        :func:`.laws.holonomic_acceleration`: the readable twin of ``holonomic_law``."""
        rq, rqd, rqdd = self.ref_fields(t, self.law_fields)
        return holonomic_acceleration(
            self.robot.coordinates(q, check=False),
            np.asarray(eta, dtype=float),
            rq,
            rqd,
            rqdd,
            self.kp,
            self.kd,
            body=self.body,
        )

    acceleration = reference_acceleration  # the general loop runs the plain law

    def command(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """τ solving P τ = D̄ a + C̄η + Ḡ (least squares for a wide P; N·m, unsaturated)."""
        return computed_torque(self.model, q, eta, self.acceleration(t, q, eta))


class ArmLeaderFollower(Controller):
    """The diff paper's leader-follower law (14)-(18) on any differential/skid base, any arm.

    Args:
        robot: a robot with a base in :data:`LEADER_FOLLOWER_KINDS` (η = [v, ω, arm…]).
        reference: ``ref(t)`` giving ``q`` (q_d), ``eta`` (η_d), ``eta_dot`` (η̇_d), e.g.
            :class:`leader_follower_reference`.
        base_kp: the paper's [k_p1, k_p2] (1/s) on e_v, e_ω; base_k: [k1, k2, k3].
        arm_kp: position gain per arm joint (1/s², the paper's k4, k5); arm_kd: rate gain per
            arm joint (1/s, the paper's k_p3, k_p4).  One value for all, or one per joint.
        model, limits: as :class:`~.base.Controller`.
    """

    def __init__(
        self,
        robot: MobileManipulator,
        reference: Callable[..., ReferenceSample],
        *,
        base_kp: ArrayLike = (50.0, 50.0),
        base_k: ArrayLike = (50.0, 50.0, 200.0),
        arm_kp: ArrayLike = 400.0,
        arm_kd: ArrayLike = 50.0,
        model: Model | None = None,
        limits: Sequence[float] | float | None = None,
    ) -> None:
        super().__init__(robot, model=model, limits=limits)
        if robot.base_type.law != "leader-follower":
            raise MmdynError(
                f"ArmLeaderFollower needs a differential or skid base; {robot.name} has a {robot.base_kind} base: "
                f"use HolonomicComputedTorque for {', '.join(HOLONOMIC_KINDS)}"
            )
        n_arm = robot.n_eta - 2
        self.base_kp = check_gains(base_kp, 2, "leader-follower base gains [k_p1, k_p2]")
        self.base_k = check_gains(base_k, 3, "leader-follower base gains [k1, k2, k3]")
        self.arm_kp = check_gains(arm_kp, n_arm, "leader-follower arm position gains") if n_arm else np.zeros(0)
        self.arm_kd = check_gains(arm_kd, n_arm, "leader-follower arm rate gains") if n_arm else np.zeros(0)
        self.reference = reference
        idx, cont = self.coordinate_layout
        self.law_params = (np.concatenate([self.base_kp, self.base_k, self.arm_kp, self.arm_kd]),
                           np.concatenate([idx, cont]).astype(np.int64))  # fmt: skip
        if idx.shape[0] != n_arm + 3:  # ξ = [x, y, θ, arm…] and η = [v, ω, arm…] do not match: numpy law only
            self.law_kernel = None

    #: the law, compiled (:func:`~mmdyn.fast.laws.leader_follower_law`, the compiled closed
    #: loop's law 1); :meth:`reference_acceleration` is its plain reference, run by the general loop
    law_kernel: Any = staticmethod(leader_follower_law)
    law_fields = ("q", "eta", "eta_dot")

    def errors(self, t: float, q: np.ndarray, eta: np.ndarray) -> dict[str, np.ndarray]:
        """e (12), e_r (13), e_η, e_φ and e_Γ at (t, q, η) (:func:`.laws.leader_follower_errors`)."""
        return leader_follower_errors(self.robot.coordinates(q, check=False), eta, self.ref(t))

    def reference_acceleration(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """The reduced acceleration of (14)-(18) with per-joint arm gains by
        :func:`.laws.leader_follower_acceleration`: the readable twin of ``leader_follower_law``."""
        rq, reta, retad = self.ref_fields(t, self.law_fields)
        return leader_follower_acceleration(
            self.robot.coordinates(q, check=False),
            np.asarray(eta, dtype=float),
            rq,
            reta,
            retad,
            self.base_kp,
            self.base_k,
            self.arm_kp,
            self.arm_kd,
        )

    acceleration = reference_acceleration  # the general loop runs the plain law

    def command(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """τ solving P τ = D̄ a + C̄η + Ḡ (least squares for a wide P; N·m, unsaturated)."""
        return computed_torque(self.model, q, eta, self.acceleration(t, q, eta))
