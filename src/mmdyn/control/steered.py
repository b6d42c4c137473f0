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

__all__ = ["SteeredTracking", "steered_reference", "SteeredGeometry", "steered_geometry"]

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
        """(u, β, u̇, β̇) of the steered wheel for the origin's body speed v, yaw rate ω and
        their rates; β on the branch (forward or reversed wheel) nearest ``near``."""
        v, w, v_dot, w_dot = (np.asarray(a, dtype=float) for a in (v, w, v_dot, w_dot))
        gx, gy = v - w * self.b, w * self.L
        hx, hy = v_dot - w_dot * self.b, w_dot * self.L  # ġ
        d0x, d0y = self.d0
        psi = np.arctan2(d0x * gy - d0y * gx, d0x * gx + d0y * gy)
        beta = self.sigma * psi
        beta = beta + np.pi * np.round((np.asarray(near, dtype=float) - beta) / np.pi)
        c, s = np.cos(self.sigma * beta), np.sin(self.sigma * beta)
        dx, dy = c * d0x - s * d0y, s * d0x + c * d0y  # d(β)
        u = dx * gx + dy * gy
        u_dot = dx * hx + dy * hy  # ḋ ⟂ g: only ġ counts
        g2 = gx * gx + gy * gy
        if np.any(g2 < 1e-12):
            raise MmdynError(
                "steered law: the steered wheel's commanded velocity is zero, its steering angle undefined"
            )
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
