r"""The control laws, compiled: each writes the reduced acceleration ``a`` its law asks for.

A law is ``law(q, eta, r0, r1, r2, pf, pi, out)``: the Pinocchio configuration ``q``, the
reduced velocity ``η``, the three reference fields at the time (the controller's
``law_fields``), float and int parameters ``(pf, pi)`` (the controller's ``law_params``);
it writes ``a`` (robot's η coordinates, ``out.shape[0] = n_η``) into ``out``.  The plain
references a reader reads are in :mod:`mmdyn.control.laws` (``tests/test_references.py``:
equal ≤ 1e-12).  One kernel per law kind, for any robot of that kind — the papers'
controllers (:class:`~mmdyn.papers.omni.OmniComputedTorque`,
:class:`~mmdyn.papers.diff.DiffLeaderFollower`) and the generic ones
(:mod:`mmdyn.control.generic`) hand them their gains in the same layout:

* :func:`holonomic_law` — the omni paper's (33) on any holonomic base;
* :func:`leader_follower_law` — the diff paper's (14)-(18) on any differential/skid base,
  each arm joint its own gains.

The minimal coordinates ξ = [x, y, θ, joints…] are read from ``q`` as
:meth:`mmdyn.Robot.coordinates` does: ``x, y = q[0], q[1]``, ``θ = atan2(q[3], q[2])``, each
independent joint at its q index (continuous joints from their cos/sin).  Heading errors are
wrapped to (-π, π] as :func:`mmdyn.trajectories.sample.wrap_angle`.

:data:`LAWS` lists the laws the compiled closed loop knows and :func:`apply_law` dispatches
on their index: adding a law is one entry there and one branch here.
"""

from __future__ import annotations

import math

import numpy as np

from .kernel import kernel

__all__ = ["LAWS", "apply_law", "holonomic_law", "leader_follower_law"]


@kernel
def holonomic_law(
    q: np.ndarray,
    eta: np.ndarray,
    rq: np.ndarray,
    rqd: np.ndarray,
    rqdd: np.ndarray,
    pf: np.ndarray,
    pi: np.ndarray,
    out: np.ndarray,
) -> None:
    """The omni paper's (33) on any holonomic base: ``a = ξ̈_d + k_p e + k_d ė`` (world frame).

    ``rq, rqd, rqdd`` = ξ_d, ξ̇_d, ξ̈_d (n = n_η each); ``pf = [k_p (n), k_d (n)]``;
    ``pi = [body frame?, q index of each coordinate (n), continuous? (n)]``.  ė uses the
    world-frame rates ξ̇ (η itself, or R(θ) η_b for body-frame η); for body-frame η the
    result is ``a_b = R(θ)ᵀ v + θ̇ (dR(θ)ᵀ/dθ) ξ̇_b``.
    """
    n = out.shape[0]
    body = pi[0] != 0
    th = math.atan2(q[3], q[2])
    c, s = math.cos(th), math.sin(th)
    xd0, xd1 = eta[0], eta[1]
    if body:
        xd0, xd1 = c * eta[0] - s * eta[1], s * eta[0] + c * eta[1]
    for i in range(n):
        kp, kd = pf[i], pf[n + i]
        if i == 0:
            xi, xid = q[0], xd0
        elif i == 1:
            xi, xid = q[1], xd1
        elif i == 2:
            xi, xid = th, eta[2]
        elif pi[1 + n + i] != 0:
            j = pi[1 + i]
            xi, xid = math.atan2(q[j + 1], q[j]), eta[i]
        else:
            xi, xid = q[pi[1 + i]], eta[i]
        e = rq[i] - xi
        if i == 2:
            e = math.pi - (math.pi - e) % (2.0 * math.pi)
        out[i] = rqdd[i] + kp * e + kd * (rqd[i] - xid)
    if body:
        v0, v1, w = out[0], out[1], eta[2]
        out[0] = c * v0 + s * v1 + w * (-s * xd0 + c * xd1)
        out[1] = -s * v0 + c * v1 - w * (c * xd0 + s * xd1)


@kernel
def leader_follower_law(
    q: np.ndarray,
    eta: np.ndarray,
    rq: np.ndarray,
    reta: np.ndarray,
    retad: np.ndarray,
    pf: np.ndarray,
    pi: np.ndarray,
    out: np.ndarray,
) -> None:
    """The diff paper's (14)-(18) on any differential/skid base, each arm joint its own gains.

    ``rq`` = q_d = [x_d, y_d, θ_d, arm…] (n_η + 1), ``reta``, ``retad`` = η_d, η̇_d (n_η);
    ``pf = [k_p1, k_p2, k1, k2, k3, arm_kp (n_arm), arm_kd (n_arm)]`` (the paper's robot:
    ``arm_kp = [k4, k5]``, ``arm_kd = [k_p3, k_p4]``);
    ``pi = [q index of each of the n_η + 1 coordinates, continuous? (n_η + 1)]``.
    e_r = R(θ)ᵀ e (13), u1 = k1 e_rx, u2 = k2 v_d sinc(e_θ) e_ry + k3 e_θ,
    ``a = η̇_d + K_p e_η + (u1, u2)`` on the base (u2 summed first, as the paper groups it)
    and per arm joint ``a_j = φ̈_jd + arm_kd[j] ė_φj + arm_kp[j] e_φj``.
    """
    m = out.shape[0]
    na = m - 2
    nc = m + 1
    th = math.atan2(q[3], q[2])
    c, s = math.cos(th), math.sin(th)
    ex, ey = rq[0] - q[0], rq[1] - q[1]
    eth = math.pi - (math.pi - (rq[2] - th)) % (2.0 * math.pi)
    erx, ery = c * ex + s * ey, -s * ex + c * ey
    sinc = math.sin(eth) / eth if eth != 0.0 else 1.0
    u2 = pf[3] * reta[0] * sinc * ery + pf[4] * eth
    out[0] = retad[0] + pf[0] * (reta[0] - eta[0]) + pf[2] * erx
    out[1] = retad[1] + pf[1] * (reta[1] - eta[1]) + u2
    for j in range(na):
        k = 3 + j  # coordinate index of arm joint j
        iq = pi[k]
        phi = math.atan2(q[iq + 1], q[iq]) if pi[nc + k] != 0 else q[iq]
        out[2 + j] = retad[2 + j] + pf[5 + na + j] * (reta[2 + j] - eta[2 + j]) + pf[5 + j] * (rq[k] - phi)


#: The compiled laws the closed loop knows, by index (``ci[0]`` of :func:`mmdyn.fast.loop`):
#: 0 the holonomic computed torque, 1 the leader-follower.  (A compiled function passed as an
#: argument costs several µs per call to dispatch; a static choice by index costs nothing.)
LAWS = (holonomic_law, leader_follower_law)


@kernel(inline=True)
def apply_law(
    which: int,
    q: np.ndarray,
    eta: np.ndarray,
    r0: np.ndarray,
    r1: np.ndarray,
    r2: np.ndarray,
    pf: np.ndarray,
    pi: np.ndarray,
    out: np.ndarray,
) -> None:
    """``LAWS[which](q, eta, r0, r1, r2, pf, pi, out)``: one branch per law."""
    if which == 0:
        holonomic_law(q, eta, r0, r1, r2, pf, pi, out)
    elif which == 1:
        leader_follower_law(q, eta, r0, r1, r2, pf, pi, out)
