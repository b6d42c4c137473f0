r"""Stability evidence along the runs.

**omni** — the closed loop (34) is ``ż = A z``, ``A = [[0, I], [-K_p, -K_d]]``.  The
Lyapunov function (36) ``V(z) = ½ zᵀ P z`` with P from the Lyapunov equation (38)
``AᵀP + PA = -Q`` (Q = I here; ``scipy.linalg.solve_continuous_lyapunov``) has
``V̇ = ½ zᵀ(AᵀP + PA) z = -½ zᵀ Q z`` along (34) (the paper writes -zᵀQz; the factor ½ is
immaterial).  :func:`omni_lyapunov` solves for P and checks it is positive definite;
:func:`lyapunov_values` evaluates V(z(t)) along a run.

**diff** — conditions (30), (31): :func:`mmdyn.control.stability_conditions`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

from ...exceptions import MmdynError
from .control import closed_loop_matrix

if TYPE_CHECKING:
    from .control import OmniGains

__all__ = ["omni_lyapunov", "lyapunov_values", "linear_closed_loop"]


def omni_lyapunov(gains: OmniGains, Q: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, P, Q) with AᵀP + PA = -Q; raises if P is not symmetric positive definite."""
    A = closed_loop_matrix(gains)
    Q = np.eye(A.shape[0]) if Q is None else np.asarray(Q, dtype=float)
    P = scipy.linalg.solve_continuous_lyapunov(A.T, -Q)
    P = 0.5 * (P + P.T)
    w = np.linalg.eigvalsh(P)
    if w[0] <= 0:
        raise MmdynError(f"the Lyapunov equation (38) gave a P that is not positive definite (eigenvalue {w[0]:.3g})")
    return A, P, Q


def lyapunov_values(P: np.ndarray, z: np.ndarray) -> np.ndarray:
    """V(z) = ½ zᵀ P z for each row of z (N, 12)."""
    z = np.atleast_2d(z)
    return 0.5 * np.einsum("ni,ij,nj->n", z, P, z)


def linear_closed_loop(A: np.ndarray, z0: np.ndarray, t: np.ndarray) -> np.ndarray:
    """z(t) = expm(A t) z0 (the exact solution of (34)) at times t: shape (N, 12).

    On a uniform grid starting at 0 it propagates z_{k+1} = expm(A Δt) z_k (A is defective
    for ζ = 1, so no eigen-decomposition); otherwise one expm per time.
    """
    t = np.asarray(t, dtype=float)
    z0 = np.asarray(z0, dtype=float)
    if t.size > 2 and abs(t[0]) < 1e-15 and np.allclose(np.diff(t), t[1] - t[0], rtol=1e-9, atol=1e-12):
        Phi = scipy.linalg.expm(A * (t[1] - t[0]))
        out = np.empty((t.size, z0.size))
        out[0] = z0
        for k in range(1, t.size):
            out[k] = Phi @ out[k - 1]
        return out
    return np.array([scipy.linalg.expm(A * tk) @ z0 for tk in t])
