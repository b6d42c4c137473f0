"""Full-tree rigid-body dynamics from Pinocchio: M(q), C(q, v), G(q), nle(q, v).

For any Pinocchio model, the equations of motion are

    M(q) v̇ + C(q, v) v + G(q) = τ,

where ``q`` is Pinocchio's configuration (``model.nq`` entries: a planar joint is
``[x, y, cos θ, sin θ]``, a continuous joint ``[cos φ, sin φ]``) and ``v`` its tangent
velocity (``model.nv`` entries: the planar joint's ``[v_x, v_y, ω]`` is a **body-frame**
twist; a revolute joint's entry is its rate).  Because ``nq != nv`` in general, move a
configuration with :func:`pinocchio.integrate`, never ``q + v*dt``.

* ``M`` is Pinocchio's CRBA (``pinocchio.crba``), symmetric positive semi-definite
  (definite unless some DOF carries no inertia, such as a massless wheel).
* ``C`` is ``pinocchio.computeCoriolisMatrix``: the Christoffel-consistent factorisation,
  so ``Ṁ = C + Cᵀ`` and ``Ṁ - 2C`` is skew-symmetric.
* ``G`` is ``pinocchio.computeGeneralizedGravity`` (= ``rnea(q, 0, 0)``).
* ``nle = C v + G`` is ``pinocchio.nonLinearEffects``.

Every function copies what it returns out of ``data``, so results stay valid after the
next call.  Units: SI (kg, m, s, N, N·m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..exceptions import DimensionError, InvalidStateError

__all__ = [
    "FullTerms",
    "check_configuration",
    "check_vector",
    "mass_matrix",
    "coriolis_matrix",
    "gravity",
    "nonlinear_effects",
    "full_terms",
    "kinetic_energy",
    "potential_energy",
]


@dataclass(frozen=True)
class FullTerms:
    """``M v̇ + C v + G = τ`` of the full kinematic tree at one state (SI units)."""

    M: np.ndarray  #: (nv, nv) mass matrix
    C: np.ndarray  #: (nv, nv) Coriolis/centrifugal matrix, Ṁ = C + Cᵀ
    G: np.ndarray  #: (nv,) generalized gravity
    nle: np.ndarray  #: (nv,) C v + G


def check_vector(x: ArrayLike, n: int, what: str, hint: str = "") -> np.ndarray:
    """``x`` as a finite float vector of length ``n``, or a clear :class:`DimensionError`."""
    arr = np.asarray(x, dtype=float)
    if arr.shape != (n,):
        raise DimensionError(f"{what} must have shape ({n},), got {arr.shape}.{' ' + hint if hint else ''}")
    if not np.all(np.isfinite(arr)):
        bad = np.flatnonzero(~np.isfinite(arr)).tolist()
        raise InvalidStateError(f"{what} has non-finite entries at indices {bad}: {arr[bad].tolist()}")
    return arr


def check_configuration(model: pin.Model, q: ArrayLike, what: str = "q") -> np.ndarray:
    """``q`` checked for shape, finiteness and unit cos/sin pairs (Pinocchio's layout)."""
    arr = check_vector(
        q,
        model.nq,
        what,
        hint="Pinocchio's layout has cos/sin pairs for planar and continuous joints "
        "(nq != nv); build one with robot.configuration(...).",
    )
    if not pin.isNormalized(model, arr, 1e-9):
        raise InvalidStateError(
            f"{what} is not on the configuration manifold: a cos/sin pair (planar base or "
            f"continuous joint) is not of unit norm. Normalise it with "
            f"pinocchio.normalize(model, q), or build it with robot.configuration(...)."
        )
    return arr


def mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """M(q) by CRBA, as a full symmetric (nv, nv) array."""
    M = pin.crba(model, data, q)
    return np.triu(M) + np.triu(M, 1).T


def coriolis_matrix(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """C(q, v) with Ṁ = C + Cᵀ (``pinocchio.computeCoriolisMatrix``)."""
    return pin.computeCoriolisMatrix(model, data, q, v).copy()


def gravity(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """G(q) = ∂V/∂q in tangent coordinates (``pinocchio.computeGeneralizedGravity``)."""
    return pin.computeGeneralizedGravity(model, data, q).copy()


def nonlinear_effects(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """C(q, v) v + G(q) (``pinocchio.nonLinearEffects``)."""
    return pin.nonLinearEffects(model, data, q, v).copy()


def full_terms(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> FullTerms:
    """M, C, G and nle at ``(q, v)``; inputs are checked (shape, finiteness, manifold)."""
    q = check_configuration(model, q)
    v = check_vector(v, model.nv, "v")
    return FullTerms(
        M=mass_matrix(model, data, q),
        C=coriolis_matrix(model, data, q, v),
        G=gravity(model, data, q),
        nle=nonlinear_effects(model, data, q, v),
    )


def kinetic_energy(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> float:
    """½ vᵀ M(q) v in J."""
    return float(pin.computeKineticEnergy(model, data, q, v))


def potential_energy(model: pin.Model, data: pin.Data, q: np.ndarray) -> float:
    """Gravitational potential energy in J (zero at the world origin's height)."""
    return float(pin.computePotentialEnergy(model, data, q))
