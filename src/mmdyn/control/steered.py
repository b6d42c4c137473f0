r"""A tracking law for the (1,1) steered base (a tricycle with any arm): flatness
feed-forward, a Kanayama kinematic loop on the fixed axle's point, computed torque inside.

The pattern is :class:`~.generic.ArmLeaderFollower`'s: a kinematic outer loop on the base
makes the desired reduced acceleration, computed torque (:func:`~.base.computed_torque`,
τ = P⁺(D̄ a + C̄η + Ḡ)) makes it happen.  On a (1,1) base (:mod:`mmdyn.bases.steered`) with
η = [u, β̇, arm rates…] and the base frame's origin on the fixed axle's line (rolling along
the base x axis), the origin moves as a unicycle: ``v_y = 0``, body speed v and yaw rate ω.

**Flatness (the reference, :class:`steered_reference`).**  The origin follows the path with
the heading θ_d of the path's tangent, speed v_d and yaw rate ω_d = κ_d v_d.  The steered
wheel, at ``p_s = (L, b)`` in the base frame, then moves at ``g = (v - ω b, ω L)``, so its
steering angle is the direction of g from its rolling direction at β = 0 and its rolling
speed ``u = d(β)·g``; with b = 0 these are β_d = atan(L κ_d) and u_d = v_d / cos β_d.
β̇_d and u̇_d follow exactly from the path's third derivatives; β̈_d by a central difference
of β̇_d (the paths give derivatives up to order 3).

**The law (:class:`SteeredTracking`).**  With the pose error in the body frame
``e_x, e_y`` (m), ``e_θ = θ_d − θ`` (wrapped), Kanayama's kinematic law

.. math:: v_c = v_d \cos e_θ + k_1 e_x, \qquad ω_c = ω_d + v_d (k_2 e_y + k_3 \sin e_θ)

gives the base velocity the origin should have; the wheel map above turns (v_c, ω_c) into
(u_c, β_c) and, with the errors' exact rates (from the measured η), (u̇_c, β̇_c).  The
reduced acceleration is

.. math:: \dot u = \dot u_c + k_u (u_c - u), \qquad
          \ddot β = \ddot β_d + k_{dβ} (\dot β_c - \dot β) + k_{pβ} (β_c - β),

and per arm joint ``φ̈ = φ̈_d + arm_kd ė_φ + arm_kp e_φ``.  With an exact model the closed
loop is η̇ = a, so the base obeys Kanayama's kinematic loop up to the (fast) lag of u and β
behind their commands: locally, the lateral error's poles are the roots of
``s² + v_d k_3 s + v_d² k_2`` and the longitudinal one is ``-k_1``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..exceptions import MmdynError
from ..trajectories.planar import PlanarPath, heading
from ..trajectories.sample import ReferenceSample, wrap_angle
from .base import Controller, Model, check_gains, computed_torque
from .generic import _HarmonicArm

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from ..trajectories.harmonic import Harmonic

__all__ = [
    "SteeredTracking",
    "SwerveTracking",
    "steered_reference",
    "swerve_reference",
    "SteeredGeometry",
    "steered_geometry",
    "swerve_geometry",
]

#: the step (s) of the central difference giving β̈_d from β̇_d
BETA_DDOT_STEP = 1e-4


class SteeredGeometry:
    """What the law needs of a (1,1) base: the steered wheel at ``(L, b)`` (m, base frame),
    its rolling direction ``d0`` at β = 0 and the steer axis' sign σ."""

    def __init__(self, L: float, b: float, d0: np.ndarray, sigma: float) -> None:
        self.L, self.b, self.d0, self.sigma = float(L), float(b), np.asarray(d0, dtype=float), float(sigma)

    def wheel(
        self, v: ArrayLike, w: ArrayLike, v_dot: ArrayLike, w_dot: ArrayLike, near: ArrayLike = 0.0
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(u, β, u̇, β̇) of the steered wheel for the origin's body speed v, yaw rate ω
        (``v_y = 0``) and their rates; β on the branch (forward or reversed wheel) nearest ``near``."""
        zero = np.zeros_like(np.asarray(v, dtype=float))
        return self.wheel_of_twist(v, zero, w, v_dot, zero, w_dot, near)

    def wheel_of_twist(
        self,
        vx: ArrayLike,
        vy: ArrayLike,
        w: ArrayLike,
        vx_dot: ArrayLike,
        vy_dot: ArrayLike,
        w_dot: ArrayLike,
        near: ArrayLike = 0.0,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(u, β, u̇, β̇) of the wheel for the body twist (v_x, v_y, ω) and its rate: the wheel
        moves at ``g = (v_x − ω b, v_y + ω L)``, β is the direction of g (branch nearest
        ``near``), ``u = d(β)·g``, ``u̇ = d(β)·ġ``, ``β̇ = σ (g × ġ)/|g|²``."""
        vx, vy, w, vx_dot, vy_dot, w_dot = (np.asarray(a, dtype=float) for a in (vx, vy, w, vx_dot, vy_dot, w_dot))
        gx, gy = vx - w * self.b, vy + w * self.L
        hx, hy = vx_dot - w_dot * self.b, vy_dot + w_dot * self.L  # ġ
        g2 = gx * gx + gy * gy
        if np.any(g2 < 1e-12):
            raise MmdynError(
                "steered law: the steered wheel's commanded velocity is zero, its steering angle undefined"
            )
        d0x, d0y = self.d0
        psi = np.arctan2(d0x * gy - d0y * gx, d0x * gx + d0y * gy)
        beta = self.sigma * psi
        beta = beta + np.pi * np.round((np.asarray(near, dtype=float) - beta) / np.pi)
        c, s = np.cos(self.sigma * beta), np.sin(self.sigma * beta)
        dx, dy = c * d0x - s * d0y, s * d0x + c * d0y  # d(β)
        u = dx * gx + dy * gy
        u_dot = dx * hx + dy * hy  # ḋ ⟂ g: only ġ counts
        beta_dot = self.sigma * (gx * hy - gy * hx) / g2
        return u, beta, u_dot, beta_dot


def steered_geometry(robot: MobileManipulator) -> SteeredGeometry:
    """The :class:`SteeredGeometry` of ``robot``'s (1,1) base; :class:`MmdynError` unless the
    base frame's origin is on the fixed axle's line and the axle rolls along the base x axis."""
    bm = robot.base_map
    if getattr(bm, "mode", None) != "1,1":
        raise MmdynError(f"the steered law needs a (1,1) 'steered' base; {robot.name} has a {robot.base_kind} base")
    w = bm.fixed[0]
    d, pr = np.asarray(w.direction[:2], dtype=float), np.asarray(w.position[:2], dtype=float)
    if abs(d[1]) > 1e-6 or abs(float(d @ pr)) > 1e-6:
        raise MmdynError(
            f"the steered law tracks the base frame's origin as the fixed axle's point: {robot.name}'s axle "
            f"{w.joint!r} must roll along the base x axis with the origin on its line (it rolls along "
            f"{d.round(6).tolist()}, {float(d @ pr):.3g} m ahead of the origin)"
        )
    s = bm.steered[0]
    return SteeredGeometry(s.position[0], s.position[1], s.wheel.direction[:2], s.sigma)


class steered_reference:  # noqa: N801 - a callable reference, named like the other builders
    """q_d = [x_d, y_d, θ_d, arm…], η_d = [u_d, β̇_d, arm rates…], η̇_d = [u̇_d, β̈_d, arm accelerations…]
    for a (1,1) base whose origin follows ``path`` (heading from the path) with one Harmonic per
    arm joint; the wheel's (u_d, β_d) by flatness (module docstring).  ``beta(t)`` gives β_d."""

    def __init__(self, path: PlanarPath, arm: Sequence[Harmonic], geometry: SteeredGeometry) -> None:
        self.path = path
        self.geometry = geometry
        self._arm = _HarmonicArm(arm, len(tuple(arm)))

    def _wheel(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        h = heading(self.path, t)
        return self.geometry.wheel(h.v, h.theta_dot, h.v_dot, h.theta_ddot)

    def beta(self, t: ArrayLike) -> np.ndarray:
        """β_d(t) (rad)."""
        return self._wheel(np.asarray(t, dtype=float))[1]

    def __call__(self, t: ArrayLike) -> ReferenceSample:
        """The reference at ``t`` (s; a time or an array of times)."""
        t = np.asarray(t, dtype=float)
        p = self.path.derivatives(t, 2)
        h = heading(self.path, t)
        u, _, u_dot, beta_dot = self.geometry.wheel(h.v, h.theta_dot, h.v_dot, h.theta_ddot)
        step = BETA_DDOT_STEP
        beta_ddot = (self._wheel(t + step)[3] - self._wheel(t - step)[3]) / (2.0 * step)
        a = [self._arm.eval(t, k) for k in range(3)]
        q = np.concatenate([p[0], np.asarray(h.theta)[..., None], a[0]], axis=-1)
        qd = np.concatenate([p[1], np.asarray(h.theta_dot)[..., None], a[1]], axis=-1)
        qdd = np.concatenate([p[2], np.asarray(h.theta_ddot)[..., None], a[2]], axis=-1)
        eta = np.concatenate([np.stack([u, beta_dot], axis=-1), a[1]], axis=-1)
        eta_dot = np.concatenate([np.stack([u_dot, beta_ddot], axis=-1), a[2]], axis=-1)
        return ReferenceSample(t, q, qd, qdd, eta, eta_dot)


class SteeredTracking(Controller):
    """Flatness + Kanayama + computed torque on a (1,1) steered base with any arm (module docstring).

    Args:
        robot: a robot with a ``steered`` base (η = [u, β̇, arm…]).
        reference: ``ref(t)`` giving ``q``, ``qdot``, ``qddot`` (ξ_d and its rates) and
            ``eta_dot`` (β̈_d in its entry 1), e.g. :class:`steered_reference`.
        base_k: Kanayama's [k1 (1/s), k2 (1/m²), k3 (1/m)].
        ku: the rolling speed's loop (1/s); kp_beta, kd_beta: the steering angle's (1/s², 1/s).
        arm_kp, arm_kd: per arm joint (1/s², 1/s); one value for all, or one per joint.
        model, limits: as :class:`~.base.Controller`.
    """

    def __init__(
        self,
        robot: MobileManipulator,
        reference: Callable[..., ReferenceSample],
        *,
        base_k: ArrayLike = (3.0, 16.0, 8.0),
        ku: float = 20.0,
        kp_beta: float = 400.0,
        kd_beta: float = 40.0,
        arm_kp: ArrayLike = 100.0,
        arm_kd: ArrayLike = 20.0,
        model: Model | None = None,
        limits: Sequence[float] | float | None = None,
    ) -> None:
        super().__init__(robot, model=model, limits=limits)
        if robot.base_type.law != "steered" or getattr(robot.base_map, "mode", None) != "1,1":
            raise MmdynError(f"SteeredTracking needs a (1,1) 'steered' base; {robot.name} has a {robot.base_kind} base")
        self.geometry = steered_geometry(robot)
        n_arm = robot.n_eta - 2
        self.base_k = check_gains(base_k, 3, "steered law Kanayama gains [k1, k2, k3]")
        self.inner = check_gains([ku, kp_beta, kd_beta], 3, "steered law inner gains [ku, kp_beta, kd_beta]")
        self.arm_kp = check_gains(arm_kp, n_arm, "steered law arm position gains") if n_arm else np.zeros(0)
        self.arm_kd = check_gains(arm_kd, n_arm, "steered law arm rate gains") if n_arm else np.zeros(0)
        self.reference = reference

    def errors(self, t: float, q: np.ndarray, eta: np.ndarray) -> dict[str, np.ndarray]:
        """The body-frame pose error [e_x, e_y, e_θ] and the arm errors e_φ at (t, q, η)."""
        (rq,) = self.ref_fields(t, ("q",))
        xi = self.robot.coordinates(q, check=False)
        c, s = math.cos(xi[2]), math.sin(xi[2])
        dx, dy = rq[0] - xi[0], rq[1] - xi[1]
        return {
            "e_r": np.array([c * dx + s * dy, -s * dx + c * dy, wrap_angle(float(rq[2] - xi[2]))]),
            "e_phi": np.asarray(rq[3:] - xi[3:], dtype=float),
        }

    def reference_acceleration(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """The reduced acceleration [u̇, β̈, φ̈…] of the law (module docstring)."""
        rq, rqd, rqdd, retad = self.ref_fields(t, ("q", "qdot", "qddot", "eta_dot"))
        eta = np.asarray(eta, dtype=float)
        xi = self.robot.coordinates(q, check=False)
        bm = self.robot.base_map
        beta = float(bm.angles(q)[0])
        twist = bm.S(q)[0:3] @ eta[:2]  # body frame [v_x, v_y (= 0), ω]
        v, w = float(twist[0]), float(twist[2])
        # the reference's unicycle: speed, yaw rate and their rates
        vd = math.hypot(rqd[0], rqd[1])
        vd_dot = float(rqd[0] * rqdd[0] + rqd[1] * rqdd[1]) / vd
        wd, wd_dot = float(rqd[2]), float(rqdd[2])
        c, s = math.cos(xi[2]), math.sin(xi[2])
        dx, dy = rq[0] - xi[0], rq[1] - xi[1]
        ex, ey = c * dx + s * dy, -s * dx + c * dy
        eth = wrap_angle(float(rq[2] - xi[2]))
        ex_dot = w * ey - v + vd * math.cos(eth)
        ey_dot = -w * ex + vd * math.sin(eth)
        eth_dot = wd - w
        k1, k2, k3 = self.base_k
        vc = vd * math.cos(eth) + k1 * ex
        wc = wd + vd * (k2 * ey + k3 * math.sin(eth))
        vc_dot = vd_dot * math.cos(eth) - vd * math.sin(eth) * eth_dot + k1 * ex_dot
        wc_dot = wd_dot + vd_dot * (k2 * ey + k3 * math.sin(eth)) + vd * (k2 * ey_dot + k3 * math.cos(eth) * eth_dot)
        uc, bc, uc_dot, bc_dot = (float(x) for x in self.geometry.wheel(vc, wc, vc_dot, wc_dot, near=beta))
        ku, kpb, kdb = self.inner
        a = np.empty(self.robot.n_eta)
        a[0] = uc_dot + ku * (uc - eta[0])
        a[1] = float(retad[1]) + kdb * (bc_dot - eta[1]) + kpb * (bc - beta)
        a[2:] = rqdd[3:] + self.arm_kd * (rqd[3:] - eta[2:]) + self.arm_kp * (rq[3:] - xi[3:])
        return a

    acceleration = reference_acceleration  # the general loop runs the plain law

    def command(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """τ solving P τ = D̄ a + C̄η + Ḡ (minimum norm for a wide P; N·m, unsaturated)."""
        return computed_torque(self.model, q, eta, self.acceleration(t, q, eta))


# ---------------------------------------------------------------------- (1,2): the swerve


def swerve_geometry(robot: MobileManipulator) -> SteeredGeometry:
    """The :class:`SteeredGeometry` of the reference wheel of ``robot``'s (1,2) swerve base."""
    bm = robot.base_map
    if getattr(bm, "mode", None) != "1,2":
        raise MmdynError(f"the swerve law needs a (1,2) 'swerve' base; {robot.name} has a {robot.base_kind} base")
    s = bm.steered[0]
    return SteeredGeometry(s.position[0], s.position[1], s.wheel.direction[:2], s.sigma)


def _body_twist(
    theta: ArrayLike, theta_dot: ArrayLike, p1: np.ndarray, p2: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Body-frame velocity ``b = R(θ)ᵀ ṗ`` and its rate ``ḃ = R(θ)ᵀ p̈ + θ̇ (b_y, −b_x)``."""
    th, w = np.asarray(theta, dtype=float), np.asarray(theta_dot, dtype=float)
    c, s = np.cos(th), np.sin(th)
    bx, by = c * p1[..., 0] + s * p1[..., 1], -s * p1[..., 0] + c * p1[..., 1]
    ax, ay = c * p2[..., 0] + s * p2[..., 1], -s * p2[..., 0] + c * p2[..., 1]
    return bx, by, ax + w * by, ay - w * bx


class swerve_reference:  # noqa: N801 - a callable reference, named like the other builders
    """q_d = [x_d, y_d, θ_d, arm…], η_d = [u_d, β̇_ad, κ̇_d, arm rates…] and η̇_d for a (1,2)
    swerve base whose origin follows ``path`` with the heading ``theta`` (a Harmonic, default
    constant 0: the base's own heading, not the path's, so the base moves sideways), one
    Harmonic per arm joint.  The reference wheel's (u_d, β_ad) from its velocity
    ``g = b + ω perp(p_a)`` (b the origin's body-frame velocity), κ_d = ω_d / u_d; the second
    rates by a central difference of the first (on the same wheel branch)."""

    def __init__(
        self, path: PlanarPath, arm: Sequence[Harmonic], geometry: SteeredGeometry, *, theta: Harmonic | None = None
    ) -> None:
        from ..trajectories.harmonic import Harmonic

        self.path = path
        self.geometry = geometry
        self.theta = Harmonic.constant(0.0) if theta is None else theta
        self._arm = _HarmonicArm(arm, len(tuple(arm)))

    def wheel(self, t: ArrayLike, near: ArrayLike = 0.0) -> tuple[np.ndarray, ...]:
        """(u, β_a, u̇, β̇_a, κ, κ̇) of the reference wheel at ``t`` (branch nearest ``near``)."""
        t = np.asarray(t, dtype=float)
        _, p1, p2 = self.path.derivatives(t, 2)
        th, w, w_dot = (self.theta(t, k) * np.ones_like(t) for k in range(3))
        bx, by, bx_dot, by_dot = _body_twist(th, w, p1, p2)
        u, beta, u_dot, beta_dot = self.geometry.wheel_of_twist(bx, by, w, bx_dot, by_dot, w_dot, near)
        return u, beta, u_dot, beta_dot, w / u, (w_dot * u - w * u_dot) / (u * u)

    def __call__(self, t: ArrayLike) -> ReferenceSample:
        """The reference at ``t`` (s; a time or an array of times)."""
        t = np.asarray(t, dtype=float)
        p = self.path.derivatives(t, 2)
        u, beta, u_dot, beta_dot, _, kappa_dot = self.wheel(t)
        step = BETA_DDOT_STEP
        hi, lo = self.wheel(t + step, beta), self.wheel(t - step, beta)
        beta_ddot = (hi[3] - lo[3]) / (2.0 * step)
        kappa_ddot = (hi[5] - lo[5]) / (2.0 * step)
        a = [self._arm.eval(t, k) for k in range(3)]
        th = [(self.theta(t, k) * np.ones_like(t))[..., None] for k in range(3)]
        q = np.concatenate([p[0], th[0], a[0]], axis=-1)
        qd = np.concatenate([p[1], th[1], a[1]], axis=-1)
        qdd = np.concatenate([p[2], th[2], a[2]], axis=-1)
        eta = np.concatenate([np.stack([u, beta_dot, kappa_dot], axis=-1), a[1]], axis=-1)
        eta_dot = np.concatenate([np.stack([u_dot, beta_ddot, kappa_ddot], axis=-1), a[2]], axis=-1)
        return ReferenceSample(t, q, qd, qdd, eta, eta_dot)


class SwerveTracking(Controller):
    r"""A tracking law for the (1,2) swerve base with any arm: a holonomic kinematic loop on
    the pose, the reference wheel's (u, β_a, κ) from the commanded twist, computed torque.

    The commanded world velocity and yaw rate are ``V_c = ṗ_d + k_pos (p_d − p)``,
    ``ω_c = θ̇_d + k_theta e_θ`` (so the pose errors decay at k_pos, k_theta); in the body
    frame ``b_c = R(θ)ᵀ V_c``.  The reference wheel must move at ``g = b_c + ω_c perp(p_a)``:
    its steering angle β_c is the direction of g (the branch nearest the measured β_a), its
    speed ``u_c = d(β_c)·g`` and the curvature ``κ_c = ω_c / u_c``; their rates follow exactly
    from the errors' rates (the measured η).  The reduced acceleration:
    ``u̇ = u̇_c + k_u (u_c − u)``, ``β̈_a = β̈_d + k_dβ (β̇_c − β̇_a) + k_pβ (β_c − β_a)``,
    ``κ̈ = κ̈_d + k_dκ (κ̇_c − κ̇) + k_pκ (κ_c − κ)``, the arm joints' PD; τ = P⁺(D̄ a + C̄η + Ḡ).
    Singular where u_c = 0 (κ = ∞: the ICR at the reference wheel), as the base.

    Args:
        robot: a robot with a ``swerve`` base (η = [u, β̇_a, κ̇, arm…]).
        reference: e.g. :class:`swerve_reference` (``q``, ``qdot``, ``qddot``, ``eta``, ``eta_dot``).
        k_pos, k_theta: the pose loop (1/s); ku (1/s), kp_beta/kp_kappa (1/s²),
            kd_beta/kd_kappa (1/s): the inner loops; arm_kp, arm_kd: per arm joint.
        model, limits: as :class:`~.base.Controller`.
    """

    def __init__(
        self,
        robot: MobileManipulator,
        reference: Callable[..., ReferenceSample],
        *,
        k_pos: float = 2.0,
        k_theta: float = 2.0,
        ku: float = 20.0,
        kp_beta: float = 400.0,
        kd_beta: float = 40.0,
        kp_kappa: float = 400.0,
        kd_kappa: float = 40.0,
        arm_kp: ArrayLike = 100.0,
        arm_kd: ArrayLike = 20.0,
        model: Model | None = None,
        limits: Sequence[float] | float | None = None,
    ) -> None:
        super().__init__(robot, model=model, limits=limits)
        if robot.base_type.law != "steered" or getattr(robot.base_map, "mode", None) != "1,2":
            raise MmdynError(f"SwerveTracking needs a (1,2) 'swerve' base; {robot.name} has a {robot.base_kind} base")
        self.geometry = swerve_geometry(robot)
        n_arm = robot.n_eta - 3
        self.outer = check_gains([k_pos, k_theta], 2, "swerve law pose gains [k_pos, k_theta]")
        self.inner = check_gains(
            [ku, kp_beta, kd_beta, kp_kappa, kd_kappa],
            5,
            "swerve law inner gains [ku, kp_beta, kd_beta, kp_kappa, kd_kappa]",
        )
        self.arm_kp = check_gains(arm_kp, n_arm, "swerve law arm position gains") if n_arm else np.zeros(0)
        self.arm_kd = check_gains(arm_kd, n_arm, "swerve law arm rate gains") if n_arm else np.zeros(0)
        self.reference = reference

    def errors(self, t: float, q: np.ndarray, eta: np.ndarray) -> dict[str, np.ndarray]:
        """The world-frame pose error [e_x, e_y, e_θ] and the arm errors e_φ at (t, q, η)."""
        (rq,) = self.ref_fields(t, ("q",))
        xi = self.robot.coordinates(q, check=False)
        e = np.asarray(rq - xi, dtype=float)
        e[2] = wrap_angle(float(e[2]))
        return {"e_r": e[:3], "e_phi": e[3:]}

    def reference_acceleration(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """The reduced acceleration [u̇, β̈_a, κ̈, φ̈…] of the law (class docstring)."""
        rq, rqd, rqdd, reta, retad = self.ref_fields(t, ("q", "qdot", "qddot", "eta", "eta_dot"))
        eta = np.asarray(eta, dtype=float)
        xi = self.robot.coordinates(q, check=False)
        bm = self.robot.base_map
        angles = bm.angles(q)
        beta, kappa = float(angles[0]), float(bm.kappa(angles))
        twist = bm.S(q)[0:3] @ eta[:3]  # body frame [v_x, v_y, ω]
        c, s = math.cos(xi[2]), math.sin(xi[2])
        w = float(twist[2])
        V = np.array([c * twist[0] - s * twist[1], s * twist[0] + c * twist[1]])  # world velocity
        k_pos, k_th = self.outer
        Vc = rqd[:2] + k_pos * (rq[:2] - xi[:2])
        Vc_dot = rqdd[:2] + k_pos * (rqd[:2] - V)
        wc = float(rqd[2]) + k_th * wrap_angle(float(rq[2] - xi[2]))
        wc_dot = float(rqdd[2]) + k_th * (float(rqd[2]) - w)
        bx, by, bx_dot, by_dot = _body_twist(xi[2], w, Vc[None], Vc_dot[None])
        uc, bc, uc_dot, bc_dot = (
            float(x[0]) for x in self.geometry.wheel_of_twist(bx, by, wc, bx_dot, by_dot, wc_dot, near=beta)
        )
        kc, kc_dot = wc / uc, (wc_dot * uc - wc * uc_dot) / (uc * uc)
        flip = 1.0 if uc * float(reta[0]) >= 0.0 else -1.0  # κ changes sign with the wheel's branch
        ku, kpb, kdb, kpk, kdk = self.inner
        a = np.empty(self.robot.n_eta)
        a[0] = uc_dot + ku * (uc - eta[0])
        a[1] = float(retad[1]) + kdb * (bc_dot - eta[1]) + kpb * (bc - beta)
        a[2] = flip * float(retad[2]) + kdk * (kc_dot - eta[2]) + kpk * (kc - kappa)
        a[3:] = rqdd[3:] + self.arm_kd * (rqd[3:] - eta[3:]) + self.arm_kp * (rq[3:] - xi[3:])
        return a

    acceleration = reference_acceleration  # the general loop runs the plain law

    def command(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """τ solving P τ = D̄ a + C̄η + Ḡ (minimum norm for a wide P; N·m, unsaturated)."""
        return computed_torque(self.model, q, eta, self.acceleration(t, q, eta))
