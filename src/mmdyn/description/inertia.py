"""Physical validity of rigid-body inertias.

A rigid body's inertia tensor about its centre of mass, with principal moments
λ1 ≤ λ2 ≤ λ3, must be positive semi-definite (λ1 ≥ 0; positive definite for a body
with extent) and satisfy the triangle inequality λ1 + λ2 ≥ λ3 (because
λ_i + λ_j - λ_k = 2∫ r_k² dm ≥ 0).  A point mass (zero tensor) is valid.

Tolerance: a violation of either condition by at most ``max(RTOL × λ3, ATOL)`` is taken
for rounding in the printed numbers and accepted.  ``ATOL = 1e-7 kg·m²`` is the
moment of inertia of 1 g at 1 cm; TIAGo's antenna links (1 mg, principal moments
(−3.5e-8, 3.5e-8, 9.1e-8) kg·m², entries printed to a few digits) are inside it.  A mass
or tensor entry that is NaN or infinite is never accepted ("finiteness"), nor a negative
mass ("mass").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["InertiaViolation", "check_inertia", "inertia_matrix"]

#: Relative tolerance on both conditions (scaled by the largest principal moment).
RTOL = 1e-9
#: Absolute tolerance on both conditions, kg·m² (rounding-size violations of tiny links).
ATOL = 1e-7


@dataclass(frozen=True)
class InertiaViolation:
    """One violated condition of one link's inertia."""

    link: str
    condition: str  # "finiteness", "mass", "symmetry", "positive definiteness", "triangle inequality"
    detail: str


def inertia_matrix(
    ixx: float, iyy: float, izz: float, ixy: float = 0.0, ixz: float = 0.0, iyz: float = 0.0
) -> np.ndarray:
    """The 3×3 tensor from its six URDF entries (kg·m²)."""
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def check_inertia(link: str, mass: float, inertia: np.ndarray) -> list[InertiaViolation]:
    """Every condition that ``(mass, inertia)`` violates (an empty list if none).

    ``inertia`` is the 3×3 tensor about the CoM in kg·m².  A zero mass with a non-zero
    tensor is accepted: mmdyn's wheels are such massless rotors (their mass is lumped
    into the base, as in both papers).
    """
    out: list[InertiaViolation] = []
    inertia = np.asarray(inertia, dtype=float)
    if not np.isfinite(mass):
        out.append(InertiaViolation(link, "finiteness", f"mass = {mass!r} kg is not a finite number"))
    elif mass < 0:
        out.append(InertiaViolation(link, "mass", f"mass = {mass!r} kg is negative; it must be >= 0"))
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
        out.append(InertiaViolation(link, "finiteness", f"inertia = {inertia.tolist()!r} is not finite"))
        return out
    if not np.allclose(inertia, inertia.T, rtol=0, atol=1e-15):
        out.append(InertiaViolation(link, "symmetry", f"inertia = {inertia.tolist()!r}"))
        return out
    if not np.any(inertia):
        return out  # point mass, or a massless frame
    lam = np.linalg.eigvalsh(inertia)
    tol = max(RTOL * abs(lam[-1]), ATOL)
    fmt = ", ".join(f"{x:.4g}" for x in lam)
    if lam[0] < -tol:
        out.append(
            InertiaViolation(
                link,
                "positive definiteness",
                f"principal moments ({fmt}) kg·m²: the smallest is negative",
            )
        )
    elif lam[0] + lam[1] < lam[2] - tol:
        out.append(
            InertiaViolation(
                link,
                "triangle inequality",
                f"principal moments ({fmt}) kg·m²: {lam[0]:.6g} + {lam[1]:.6g} = {lam[0] + lam[1]:.6g} < {lam[2]:.6g}",
            )
        )
    return out
