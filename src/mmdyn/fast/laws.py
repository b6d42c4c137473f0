r"""The control laws, compiled: each writes the reduced acceleration ``a`` its law asks for.

A law is ``law(q, eta, r0, r1, r2, pf, pi, out)``: the Pinocchio configuration ``q``, the
reduced velocity ``η``, the three reference fields at the time (the controller's
``law_fields``), float and int parameters ``(pf, pi)`` (the controller's ``law_params``);
it writes ``a`` (robot's η coordinates) into ``out``.  The plain references a reader reads
are in :mod:`mmdyn.control.laws` (``tests/test_references.py``: equal ≤ 1e-12).

:data:`LAWS` lists the laws the compiled closed loop knows and :func:`apply_law` dispatches
on their index: adding a law is one entry there and one branch here.
"""

from __future__ import annotations

import math

import numpy as np

from .generic_laws import holonomic_law, leader_follower_law
from .kernel import kernel

__all__ = ["LAWS", "apply_law", "diff_law", "holonomic_law", "leader_follower_law", "omni_law"]


@kernel
def omni_law(
    q: np.ndarray,
    eta: np.ndarray,
    rq: np.ndarray,
    rqd: np.ndarray,
    rqdd: np.ndarray,
    pf: np.ndarray,
    pi: np.ndarray,
    out: np.ndarray,
) -> None:
    """v_ξ = ξ̈_d + K_p e + K_d ė into ``out`` (robot's η coordinates).

    ``rq, rqd, rqdd`` = ξ_d, ξ̇_d, ξ̈_d; ``pf`` = [k_p (n), k_d (n)]; ``pi`` = [body frame?,
    q index of each coordinate (n), continuous? (n)].  ξ = [x, y, θ, joints] is read from the
    Pinocchio ``q`` (continuous joints from their cos/sin); ė uses world-frame rates ξ̇
    (η itself, or R(θ) η_b for body-frame η); the heading error is wrapped to (-π, π].  For
    body-frame η the result is a_b = R(θ)ᵀ v_ξ,b + θ̇ (dR(θ)ᵀ/dθ) ξ̇_b.
    """
    n = out.shape[0]
    body = pi[0] != 0
    idx, cont = pi[1 : 1 + n], pi[1 + n : 1 + 2 * n]
    kp, kd = pf[:n], pf[n : 2 * n]
    th = math.atan2(q[3], q[2])
    c, s = math.cos(th), math.sin(th)
    xd0, xd1 = eta[0], eta[1]
    if body:
        xd0, xd1 = c * eta[0] - s * eta[1], s * eta[0] + c * eta[1]
    for i in range(out.shape[0]):
        if i == 0:
            xi, xid = q[0], xd0
        elif i == 1:
            xi, xid = q[1], xd1
        elif i == 2:
            xi, xid = th, eta[2]
        elif cont[i] != 0:
            xi, xid = math.atan2(q[idx[i] + 1], q[idx[i]]), eta[i]
        else:
            xi, xid = q[idx[i]], eta[i]
        e = rq[i] - xi
        if i == 2:
            e = math.pi - (math.pi - e) % (2.0 * math.pi)
        out[i] = rqdd[i] + kp[i] * e + kd[i] * (rqd[i] - xid)
    if body:
        v0, v1, w = out[0], out[1], eta[2]
        out[0] = c * v0 + s * v1 + w * (-s * xd0 + c * xd1)
        out[1] = -s * v0 + c * v1 - w * (c * xd0 + s * xd1)


@kernel
def diff_law(
    q: np.ndarray,
    eta: np.ndarray,
    rq: np.ndarray,
    reta: np.ndarray,
    retad: np.ndarray,
    pf: np.ndarray,
    pi: np.ndarray,
    out: np.ndarray,
) -> None:
    """The law (14)-(18)'s reduced acceleration into ``out`` (see DiffLeaderFollower).

    ``rq, reta, retad`` = q_d, η_d, η̇_d; ``pf`` = [k_p1..k_p4, k1..k5]; ``pi`` = [q index of
    each of the 5 coordinates, continuous? (5)].  ξ = [x, y, θ, φ1, φ2] from the Pinocchio
    ``q``; e (12), e_r = R(θ)ᵀ e (13), the heading error wrapped to (-π, π];
    u1 = k1 e_rx, u2 = k2 v_d sinc(e_θ) e_ry + k3 e_θ.
    """
    kp, k = pf[:4], pf[4:9]
    idx, cont = pi[:5], pi[5:10]
    th = math.atan2(q[3], q[2])
    c, s = math.cos(th), math.sin(th)
    ex, ey = rq[0] - q[0], rq[1] - q[1]
    eth = math.pi - (math.pi - (rq[2] - th)) % (2.0 * math.pi)
    erx, ery = c * ex + s * ey, -s * ex + c * ey
    sinc = math.sin(eth) / eth if eth != 0.0 else 1.0
    i1, i2 = idx[3], idx[4]
    phi1 = math.atan2(q[i1 + 1], q[i1]) if cont[3] != 0 else q[i1]
    phi2 = math.atan2(q[i2 + 1], q[i2]) if cont[4] != 0 else q[i2]
    u0 = k[0] * erx
    u1 = k[1] * reta[0] * sinc * ery + k[2] * eth
    u2 = k[3] * (rq[3] - phi1)
    u3 = k[4] * (rq[4] - phi2)
    out[0] = retad[0] + kp[0] * (reta[0] - eta[0]) + u0
    out[1] = retad[1] + kp[1] * (reta[1] - eta[1]) + u1
    out[2] = retad[2] + kp[2] * (reta[2] - eta[2]) + u2
    out[3] = retad[3] + kp[3] * (reta[3] - eta[3]) + u3


#: The compiled laws the closed loop knows, by index (``ci[0]`` of :func:`mmdyn.fast.loop`).
#: (A compiled function passed as an argument costs several µs per call to dispatch; a static
#: choice by index costs nothing.)
LAWS = (omni_law, diff_law, holonomic_law, leader_follower_law)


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
        omni_law(q, eta, r0, r1, r2, pf, pi, out)
    elif which == 1:
        diff_law(q, eta, r0, r1, r2, pf, pi, out)
    elif which == 2:
        holonomic_law(q, eta, r0, r1, r2, pf, pi, out)
    elif which == 3:
        leader_follower_law(q, eta, r0, r1, r2, pf, pi, out)
