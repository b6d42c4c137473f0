r"""The papers' control laws, plain: the readable references of the compiled kernels.

Each law is written here once, in numpy, from the minimal coordinates ξ = [x, y, θ, arm…]
(:meth:`mmdyn.Robot.coordinates`), the reduced velocity η and the reference fields at the
time; it returns the reduced acceleration ``a`` the law asks for (the controller then
applies the computed torque :func:`~.base.computed_torque`).  Its compiled twin in
:mod:`mmdyn.fast.laws` computes the same from the Pinocchio ``q`` inside the compiled
closed loop; ``tests/test_references.py`` checks each pair equal (≤ 1e-12) at seeded random
states:

===============================  ===============================  ==================================
law                              plain reference (here)           compiled twin, controller
===============================  ===============================  ==================================
omni (33), on any holonomic base :func:`holonomic_acceleration`   ``holonomic_law``,
                                                                  OmniComputedTorque,
                                                                  HolonomicComputedTorque
diff (14)-(18), per-joint arm    :func:`leader_follower_acceleration`  ``leader_follower_law``,
gains on any differential base                                    DiffLeaderFollower,
                                                                  ArmLeaderFollower
===============================  ===============================  ==================================

(each controller's ``reference_acceleration`` calls the function on its gains).  The
tracking errors are written once too: :func:`holonomic_errors` (the omni paper's e, ė) and
:func:`leader_follower_errors` (the diff paper's (12), (13), e_η, e_φ, e_Γ (20)), for one
state or a whole run.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..conventions import rotate, rotate_back
from ..trajectories.sample import ReferenceSample, wrap_angle

__all__ = [
    "world_rates",
    "holonomic_errors",
    "holonomic_acceleration",
    "leader_follower_errors",
    "leader_follower_acceleration",
]


def world_rates(xi: np.ndarray, eta: ArrayLike, *, body: bool) -> np.ndarray:
    """ξ̇ from η: η itself for world-frame η, ``R(θ) η_b`` on the base rates for body-frame η.

    One state (``xi`` (n,), ``eta`` (n,)) or a run ((N, n), (N, n)); a new array.
    """
    out = np.array(eta, dtype=float)
    if body:
        eta = np.asarray(eta, dtype=float)
        out[..., 0], out[..., 1] = rotate(xi[..., 2], eta[..., 0], eta[..., 1])
    return out


def holonomic_errors(
    xi: np.ndarray, eta: ArrayLike, ref_q: np.ndarray, ref_qdot: np.ndarray, *, body: bool
) -> dict[str, np.ndarray]:
    """The omni paper's errors: ``e = ξ_d - ξ`` (heading wrapped to (-π, π]), ``ė = ξ̇_d - ξ̇``.

    ``ref_q``, ``ref_qdot`` = ξ_d, ξ̇_d (world frame); ``body``: η is body-frame.  One state or
    a run (leading axis time).  Units: m, rad and m/s, rad/s per coordinate.
    """
    e = np.asarray(ref_q, dtype=float) - xi
    e[..., 2] = wrap_angle(e[..., 2])
    return {"e": e, "edot": ref_qdot - world_rates(xi, eta, body=body)}


def holonomic_acceleration(
    xi: np.ndarray,
    eta: np.ndarray,
    ref_q: np.ndarray,
    ref_qdot: np.ndarray,
    ref_qddot: np.ndarray,
    kp: np.ndarray,
    kd: np.ndarray,
    *,
    body: bool,
) -> np.ndarray:
    """The omni paper's (33): ``v = ξ̈_d + K_p e + K_d ė``, in the robot's η coordinates.

    World-frame η: ``a = v``.  Body-frame η: ``a_b = R(θ)ᵀ v + θ̇ (dR(θ)ᵀ/dθ) ξ̇`` on the base
    rates (the derivative of η_b = R(θ)ᵀ ξ̇), so the closed loop is (34) in ξ either way.
    ``kp`` (1/s²), ``kd`` (1/s): one gain per coordinate of ξ.
    """
    err = holonomic_errors(xi, eta, ref_q, ref_qdot, body=body)
    v = ref_qddot + kp * err["e"] + kd * err["edot"]
    if body:
        th, w = xi[2], eta[2]
        xid = world_rates(xi, eta, body=True)
        r0, r1 = rotate_back(th, v[0], v[1])  # R(θ)ᵀ v
        d0, d1 = rotate_back(th, xid[0], xid[1])  # R(θ)ᵀ ξ̇; θ̇ dR(θ)ᵀ/dθ ξ̇ = θ̇ [d1, -d0]
        v[0], v[1] = r0 + w * d1, r1 - w * d0
    return v


def leader_follower_errors(xi: ArrayLike, eta: ArrayLike, ref: ReferenceSample) -> dict[str, np.ndarray]:
    """The diff paper's errors at minimal coordinates ``xi`` and velocities ``eta``.

    Works on single states (shapes (3 + n_arm,), (2 + n_arm,)) or on runs ((N, …), (N, …))
    with a reference sample ``ref`` (``q`` = q_d, ``eta`` = η_d) of matching shape.  Returns
    ``e`` (12) [m, m, rad], ``e_r`` = R(θ)ᵀ e (13) [m, m, rad], ``e_eta`` (η_d - η)
    [m/s, rad/s, rad/s…], ``e_phi`` [rad] and ``e_gamma`` (20) = [e_rx, e_ry, e_θ, ė_θ, e_η1,
    then e_φj, ė_φj per arm joint] (mixed units; the paper's 9 entries for its 2-joint arm).
    """
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    rq, reta = ref.q, ref.eta
    e = rq[..., :3] - xi[..., :3]
    e[..., 2] = wrap_angle(e[..., 2])
    erx, ery = rotate_back(xi[..., 2], e[..., 0], e[..., 1])
    er = np.stack([erx, ery, e[..., 2]], axis=-1)
    e_eta = reta - eta
    e_phi = rq[..., 3:] - xi[..., 3:]
    cols = [er[..., 0], er[..., 1], er[..., 2], e_eta[..., 1], e_eta[..., 0]]
    for j in range(e_phi.shape[-1]):
        cols += [e_phi[..., j], e_eta[..., 2 + j]]
    return {"e": e, "e_r": er, "e_eta": e_eta, "e_phi": e_phi, "e_gamma": np.stack(cols, axis=-1)}


def leader_follower_acceleration(
    xi: np.ndarray,
    eta: np.ndarray,
    ref_q: np.ndarray,
    ref_eta: np.ndarray,
    ref_eta_dot: np.ndarray,
    base_kp: np.ndarray,
    base_k: np.ndarray,
    arm_kp: np.ndarray,
    arm_kd: np.ndarray,
) -> np.ndarray:
    """The diff paper's (14)-(18): the reduced acceleration, each arm joint its own gains.

    With e_r = R(θ)ᵀ e (13), ``u1 = k1 e_rx``, ``u2 = k2 v_d sinc(e_θ) e_ry + k3 e_θ``:
    ``a_v = v̇_d + k_p1 e_v + u1``, ``a_ω = ω̇_d + k_p2 e_ω + u2`` and per arm joint
    ``a_j = φ̈_jd + arm_kd[j] ė_φj + arm_kp[j] e_φj``.  ``base_kp`` = [k_p1, k_p2] (1/s),
    ``base_k`` = [k1, k2, k3]; the paper's robot: ``arm_kp`` = [k4, k5], ``arm_kd`` = [k_p3, k_p4].
    """
    th = xi[2]
    ex, ey = ref_q[0] - xi[0], ref_q[1] - xi[1]
    eth = wrap_angle(float(ref_q[2] - th))
    erx, ery = rotate_back(th, ex, ey)
    sinc = np.sin(eth) / eth if eth != 0.0 else 1.0
    k1, k2, k3 = base_k
    out = np.empty(eta.shape[0])
    out[0] = ref_eta_dot[0] + base_kp[0] * (ref_eta[0] - eta[0]) + k1 * erx
    out[1] = ref_eta_dot[1] + base_kp[1] * (ref_eta[1] - eta[1]) + k2 * ref_eta[0] * sinc * ery + k3 * eth
    out[2:] = ref_eta_dot[2:] + arm_kd * (ref_eta[2:] - eta[2:]) + arm_kp * (ref_q[3:] - xi[3:])
    return out
