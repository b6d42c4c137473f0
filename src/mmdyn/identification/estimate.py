r"""Weighted least squares on the base parameters, with their covariance.

With the samples' stacked ``y = P τ − known`` and ``W₁`` (:mod:`.base`),
``y_k = W₁,k β + P_k ε_k``: the torque noise ε (per actuator, variance σ_a²) enters each
sample through ``P_k``.  :func:`fit`:

1. ordinary least squares, ``β₀``;
2. the actuators' noise variances from its residuals, ``r_τ,k = P_k⁺ r_k``,
   ``σ_a² = Σ_k r_τ,ka² / (K − r / n_u)`` (K samples);
3. generalised least squares with ``Σ_k = P_k diag(σ²) P_kᵀ + ρ I`` (ρ = 1e-9 of its
   largest diagonal entry: rows no actuator moves are trusted, not divided by zero):
   whiten every sample by ``L_k⁻¹`` (``Σ_k = L_k L_kᵀ``), solve by QR;
4. the covariance ``Cov(β) = s² (W̃₁ᵀ W̃₁)⁻¹`` with ``s²`` the whitened residual's
   variance (1 when the noise model is right).

The standard deviations assume independent residuals: :mod:`.samples` keeps samples a
filter window apart for that.  Errors in η̇ (from differentiated encoders) are not
modelled (errors in variables): the filter must make them small against the torque noise
(``docs/identification.md`` shows how to check).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import IdentificationError
from ..inertial.regressor import ReducedRegressor
from .base import BaseParameters
from .samples import Samples

__all__ = ["Fit", "fit", "predicted_torques", "whitened_system", "torque_error"]


@dataclass(frozen=True)
class Fit:
    """A least-squares estimate of the base parameters."""

    beta: np.ndarray  #: (r,) the estimate
    cov: np.ndarray  #: (r, r) its covariance
    sigma_tau: np.ndarray  #: (nu,) the actuators' torque noise (N·m), estimated from the residuals
    s2: float  #: the whitened residual's variance
    condition: float  #: the condition number of the whitened, column-scaled W₁
    n_rows: int  #: rows of the stack
    R: np.ndarray  #: (r, r) the whitened system's R (QR of W̃₁): ‖W̃₁β − ỹ‖² = ‖Rβ − z‖² + c
    z: np.ndarray  #: (r,) Qᵀ ỹ
    rss_floor: float  #: c, the part of ‖ỹ‖² no β explains

    @property
    def std(self) -> np.ndarray:
        """The standard deviations of β."""
        return np.sqrt(np.maximum(np.diag(self.cov), 0.0))


def _stack(
    reg: ReducedRegressor, bp: BaseParameters, s: Samples
) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]]:
    Ws, ys, Ps = [], [], []
    for q, eta, ed, tau in zip(s.q, s.eta, s.eta_dot, s.tau):
        W, y = reg.evaluate(q, eta, ed, tau)
        S = reg.reduction.S(q)
        Ws.append(bp.reduce(W))
        ys.append(y)
        Ps.append(S.T @ reg.B)
    return Ws, ys, Ps


def whitened_system(
    Ws: list[np.ndarray], ys: list[np.ndarray], Ps: list[np.ndarray], sigma: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The stack whitened by ``Σ_k = P_k diag(σ²) P_kᵀ + ρ I`` (module docstring)."""
    Wt, yt = [], []
    var = np.maximum(np.asarray(sigma, dtype=float) ** 2, 1e-300)
    for W, y, P in zip(Ws, ys, Ps):
        Sig = (P * var) @ P.T
        rho = 1e-9 * max(float(np.max(np.diag(Sig))), 1e-300)
        L = np.linalg.cholesky(Sig + rho * np.eye(Sig.shape[0]))
        Wt.append(np.linalg.solve(L, W))
        yt.append(np.linalg.solve(L, y))
    return np.vstack(Wt), np.concatenate(yt)


def fit(reg: ReducedRegressor, bp: BaseParameters, samples: Samples) -> Fit:
    """The weighted least-squares estimate of β from ``samples`` (see the module docstring)."""
    Ws, ys, Ps = _stack(reg, bp, samples)
    W, y = np.vstack(Ws), np.concatenate(ys)
    r = bp.rank
    if W.shape[0] < 2 * r:
        raise IdentificationError(
            f"identification: {W.shape[0]} equations for {r} base parameters; log longer or sample faster"
        )
    norms = np.linalg.norm(W, axis=0)
    dead = [bp.names[k] for k in np.flatnonzero(norms == 0)]
    if dead:
        raise IdentificationError(
            f"identification: the log never excites {dead[:5]}{' …' if len(dead) > 5 else ''}; move the joints "
            f"and the base more (mmdyn excite)"
        )
    beta0 = np.linalg.lstsq(W, y, rcond=None)[0]
    res = y - W @ beta0
    nu = Ps[0].shape[1]
    rt = np.array(
        [np.linalg.lstsq(P, res[k * P.shape[0] : (k + 1) * P.shape[0]], rcond=None)[0] for k, P in enumerate(Ps)]
    )
    K = len(Ps)
    dof = max(K - r / max(nu, 1), 1.0)
    sigma = np.sqrt(np.sum(rt * rt, axis=0) / dof)
    if not np.any(sigma > 0):
        sigma = np.full(nu, 1e-12)
    sigma = np.maximum(sigma, 1e-9 * float(sigma.max()))
    Wt, yt = whitened_system(Ws, ys, Ps, sigma)
    scale = np.linalg.norm(Wt, axis=0)
    Q, Rs = np.linalg.qr(Wt / scale)
    z = Q.T @ yt
    # Wt = (Wt / scale) diag(scale) = Q Rs diag(scale): on β, the triangular factor is Rs diag(scale)
    R = Rs * scale[None, :]
    beta = np.linalg.solve(R, z)
    resid = yt - Wt @ beta
    s2 = float(resid @ resid / max(Wt.shape[0] - r, 1))
    Rinv = np.linalg.inv(R)
    cov = s2 * (Rinv @ Rinv.T)
    sv = np.linalg.svd(Rs, compute_uv=False)
    return Fit(
        beta=beta,
        cov=cov,
        sigma_tau=sigma * np.sqrt(s2),
        s2=s2,
        condition=float(sv[0] / sv[-1]),
        n_rows=int(Wt.shape[0]),
        R=R,
        z=z,
        rss_floor=float(yt @ yt - z @ z),
    )


def predicted_torques(reg: ReducedRegressor, bp: BaseParameters, beta: np.ndarray, samples: Samples) -> np.ndarray:
    """The torques (K, nu) the model with base parameters ``beta`` needs for the logged motion:
    ``τ̂ = τ − P⁺(y − W₁β)`` (``y = Pτ − known``), i.e. the least-squares ``P τ̂ = W₁β + known``
    nearest the measured τ where P has a null space (more actuators than η)."""
    out = []
    for q, eta, ed, tau in zip(samples.q, samples.eta, samples.eta_dot, samples.tau):
        W, y = reg.evaluate(q, eta, ed, tau)
        P = reg.reduction.S(q).T @ reg.B
        out.append(tau - np.linalg.lstsq(P, y - bp.reduce(W) @ beta, rcond=None)[0])
    return np.array(out)


def torque_error(
    reg: ReducedRegressor, bp: BaseParameters, beta: np.ndarray, samples: Samples
) -> tuple[float, np.ndarray]:
    """The rms of ``τ_measured − τ_predicted`` (:func:`predicted_torques`) on ``samples``,
    overall and per actuator (N·m)."""
    e = samples.tau - predicted_torques(reg, bp, beta, samples)
    return float(np.sqrt(np.mean(e * e))), np.sqrt(np.mean(e * e, axis=0))
