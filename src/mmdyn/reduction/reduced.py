r"""The reduced model of a constrained mobile manipulator.

With the tree dynamics :math:`M\dot v + C v + G = B\tau` and the constraint-respecting
velocities :math:`v = S(q)\eta` (:mod:`.maps`), projecting onto the admissible motions
(d'Alembert: the constraint forces do no work along :math:`S`, so :math:`S^T A^T = 0`)
gives

.. math::

    \bar D(q)\,\dot\eta + \bar C(q,\eta)\,\eta + \bar G(q) = P(q)\,\tau, \qquad v = S(q)\,\eta,

    \bar D = S^T M S, \quad \bar C = S^T M \dot S + S^T C S, \quad \bar G = S^T G,
    \quad P = S^T B,

which is the diff paper's eq. (11) and, for the omni base, the coupled model (23)/(26)
with the wheel inertia folded in (the :math:`H` term arises as
:math:`S_w^T \bar J S_w`).  :math:`\dot{\bar D} - 2\bar C` is skew-symmetric because
:math:`\dot M - 2C` is.

Implementation: one ``rnea(q, Sη, Ṡη)`` gives :math:`M\dot S\eta + C v + G` in a single
pass, so :math:`\bar C\eta + \bar G = S^T\,\mathrm{rnea}(q, S\eta, \dot S\eta)`.  The formulas
are written once, plainly, in :func:`plain_terms` and :func:`plain_eta_dot` — the reference a
reader reads, which the benchmark's straightforward baseline (:mod:`mmdyn.perf.reference`)
also runs.  For the built-in velocity maps (``S(q) = S₀ R_b(θ)``, :mod:`.form`) their compiled
twin in :mod:`mmdyn.fast` runs instead (:func:`mmdyn.fast.compile` decides; tested equal
≤ 1e-12); other maps use the plain functions (``generic=True`` forces that).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple, cast

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..dynamics import check_configuration, check_vector, mass_matrix
from ..dynamics.threads import PerThread
from ..exceptions import MmdynError
from ..fast import Compiled, compile
from .form import fast_form
from .maps import Reduction
from .passive import PassiveForces

try:  # scipy (an extra, mmdyn[sim]): LAPACK's Cholesky solve; without it numpy's (≤ 1e-12 apart, tested)
    import scipy.linalg as _scipy_linalg
except ImportError:  # the core install
    _scipy_linalg = None

__all__ = ["ReducedTerms", "ReducedDynamics", "PlainTerms", "plain_terms", "plain_eta_dot"]


class ReducedTerms(NamedTuple):
    """``D̄ η̇ + C̄ η + Ḡ = P τ`` at one state (SI units; η as in ``Reduction.names``).

    Immutable (a named tuple: built in one call on ``robot.reduced``'s hot path; ``_replace``
    gives a changed copy)."""

    D: np.ndarray  #: (nη, nη) D̄ = Sᵀ M S
    C: np.ndarray | None  #: (nη, nη) C̄ = Sᵀ M Ṡ + Sᵀ C S (None unless asked for)
    Ceta: np.ndarray  #: (nη,) C̄ η
    G: np.ndarray  #: (nη,) Ḡ = Sᵀ G
    P: np.ndarray  #: (nη, nu) P = Sᵀ B
    S: np.ndarray  #: (nv, nη)
    Sdot_eta: np.ndarray  #: (nv,) Ṡ η
    F: np.ndarray | None = None  #: (nη,) Sᵀ f: passive joints' spring–damper force (:mod:`.passive`), or None

    @property
    def h(self) -> np.ndarray:
        """C̄ η + Ḡ (− Sᵀ f with passive joints): the reduced bias force, D̄ η̇ + h = P τ."""
        return self.Ceta + self.G if self.F is None else self.Ceta + self.G - self.F


class PlainTerms(NamedTuple):
    """The reduced model's terms at one state, as :func:`plain_terms` computes them."""

    M: np.ndarray  #: (nv, nv) the tree's mass matrix
    D: np.ndarray  #: (nη, nη) D̄ = Sᵀ M S
    h: np.ndarray  #: (nη,) C̄ η + Ḡ = Sᵀ rnea(q, Sη, Ṡη)
    P: np.ndarray  #: (nη, nu) P = Sᵀ B
    S: np.ndarray  #: (nv, nη)
    v: np.ndarray  #: (nv,) v = S η
    Sdot_eta: np.ndarray  #: (nv,) Ṡ η


def plain_terms(
    model: pin.Model, data: pin.Data, reduction: Reduction, B: np.ndarray, q: np.ndarray, eta: np.ndarray
) -> PlainTerms:
    """D̄, C̄η + Ḡ and P at ``(q, η)``, plainly: the reduced dynamics' reference.

    ``S = S(q)``, ``v = S η``, ``D̄ = Sᵀ M S`` (M by CRBA), ``C̄η + Ḡ = Sᵀ rnea(q, v, Ṡη)``
    (one pass: ``M Ṡη + C v + G``), ``P = Sᵀ B``.  No input checks (the caller's).
    """
    S = reduction.S(q)
    Sdot_eta = reduction.Sdot_eta(q, eta)
    v = S @ eta
    M = mass_matrix(model, data, q)
    D = S.T @ M @ S
    h = S.T @ pin.rnea(model, data, q, v, Sdot_eta)
    P = S.T @ B
    return PlainTerms(M=M, D=D, h=h, P=P, S=S, v=v, Sdot_eta=Sdot_eta)


def plain_eta_dot(
    terms: Any, tau: np.ndarray, solve: Callable[[np.ndarray, np.ndarray], np.ndarray] = np.linalg.solve
) -> np.ndarray:
    """Forward dynamics from the terms (anything with ``.D``, ``.P``, ``.h``):
    ``η̇ = D̄⁻¹ (P τ - C̄η - Ḡ)``, ``solve(D̄, rhs)`` a dense solve unless given."""
    return solve(terms.D, terms.P @ tau - terms.h)


def _cholesky_solve(D: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """D⁻¹ rhs with numpy alone (the core install has no scipy): D = L Lᵀ (raises
    :class:`numpy.linalg.LinAlgError` unless D is positive definite), then L y = rhs, Lᵀ x = y."""
    L = np.linalg.cholesky(D)
    return np.linalg.solve(L.T, np.linalg.solve(L, rhs))


class ReducedDynamics:
    """Evaluate and integrate ``D̄ η̇ + C̄ η + Ḡ = P τ`` for a Pinocchio model.

    Args:
        model: the full tree (planar root joint first).
        reduction: its velocity map ``v = S(q) η``.
        B: (nv, nu) actuator map: tree generalized force = ``B τ``.
        passive: spring–damper joints (:class:`~.passive.PassiveForces`): ``Sᵀ f(q, v)`` joins
            ``P τ`` (numpy path only).

    Thread-safe: Pinocchio's ``Data`` (:attr:`data`) is per thread, as the compiled twin's
    memo and buffers are (:meth:`mmdyn.fast.Compiled.scratch`).
    """

    def __init__(
        self,
        model: pin.Model,
        reduction: Reduction,
        B: np.ndarray,
        *,
        generic: bool = False,
        passive: PassiveForces | None = None,
    ) -> None:
        self.model = model
        self._data = PerThread(model.createData)  # each thread's Pinocchio Data
        self.reduction = reduction
        self.B = np.asarray(B, dtype=float)
        if self.B.shape[0] != model.nv:
            raise MmdynError(f"B must have {model.nv} rows (model.nv), got {self.B.shape}")
        self.n_eta = reduction.n_eta
        self.nu = self.B.shape[1]
        #: the compiled reduced dynamics (:func:`mmdyn.fast.compile`), or None: the numpy path
        self.passive = passive if passive is not None and len(passive) else None  #: spring–dampers, or None
        form = None if generic else fast_form(reduction, self.passive)
        self.fast: Compiled | None = compile(model, form, self.B, ReducedTerms)

    @property
    def data(self) -> pin.Data:
        """This thread's Pinocchio ``Data`` (one per thread, built at its first use there)."""
        return self._data.value

    def _check(self, q: ArrayLike, eta: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        q = check_configuration(self.model, q)
        eta = check_vector(eta, self.n_eta, "eta", hint=f"reduced velocities {list(self.reduction.names)}")
        return q, eta

    def terms(self, q: ArrayLike, eta: ArrayLike, *, coriolis_matrix: bool = True) -> ReducedTerms:
        """D̄, C̄ (if ``coriolis_matrix``), C̄η, Ḡ, P, S and Ṡη at ``(q, η)``."""
        if self.fast is None or not self.fast.inputs_ok(q, eta):  # one compiled check when it applies
            q, eta = self._check(q, eta)
        model, data, red = self.model, self.data, self.reduction
        if self.fast is not None:  # the compiled twin
            M, D, h, P, S, v, Sd_eta = self.fast.terms(cast(np.ndarray, q), cast(np.ndarray, eta))
        else:  # the plain reference
            M, D, h, P, S, v, Sd_eta = plain_terms(model, data, red, self.B, cast(np.ndarray, q), cast(np.ndarray, eta))
        G = S.T @ pin.computeGeneralizedGravity(model, data, q)
        C = None
        if coriolis_matrix:
            Cfull = pin.computeCoriolisMatrix(model, data, q, v)
            C = S.T @ M @ red.Sdot(cast(np.ndarray, q), cast(np.ndarray, eta)) + S.T @ Cfull @ S
        F = None if self.passive is None else S.T @ self.passive.force(cast(np.ndarray, q), v)
        return ReducedTerms(D=D, C=C, Ceta=h - G, G=G, P=P, S=S, Sdot_eta=Sd_eta, F=F)

    def eta_dot(self, q: ArrayLike, eta: ArrayLike, tau: ArrayLike) -> np.ndarray:
        """Forward dynamics: η̇ = D̄⁻¹ (P τ - C̄ η - Ḡ)."""
        if self.fast is not None:  # inputs that need no conversion: one compiled check
            out = self.fast.checked_eta_dot(q, eta, tau)
            if out is not None:
                return out
        tau = check_vector(tau, self.nu, "tau")
        if self.fast is not None:
            q, eta = self._check(q, eta)
            return self.fast.eta_dot(q, eta, tau)
        return plain_eta_dot(self.terms(q, eta, coriolis_matrix=False), tau, self.solve)

    def solve(self, D: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """D̄⁻¹ rhs by Cholesky; a clear error if D̄ is not positive definite."""
        try:
            if _scipy_linalg is None:
                return _cholesky_solve(D, rhs)
            factor = _scipy_linalg.cho_factor(D, check_finite=False)
        except np.linalg.LinAlgError:
            w = np.linalg.eigvalsh((D + D.T) / 2)
            raise MmdynError(
                f"the reduced inertia D̄ is not positive definite (smallest eigenvalue {w[0]:.3g}): "
                f"some reduced velocity moves no inertia; check the description's masses and inertias"
            ) from None
        return _scipy_linalg.cho_solve(factor, rhs, check_finite=False)

    def generalized_force(self, q: ArrayLike, eta: ArrayLike, eta_dot: ArrayLike) -> np.ndarray:
        """Inverse dynamics in reduced coordinates: D̄ η̇ + C̄ η + Ḡ (= P τ)."""
        eta_dot = check_vector(eta_dot, self.n_eta, "eta_dot")
        t = self.terms(q, eta, coriolis_matrix=False)
        return t.D @ eta_dot + t.h

    def v(self, q: ArrayLike, eta: ArrayLike) -> np.ndarray:
        """Tree velocity v = S(q) η."""
        q, eta = self._check(q, eta)
        return self.reduction.S(q) @ eta

    def kinetic_energy(self, q: ArrayLike, eta: ArrayLike) -> float:
        """½ ηᵀ D̄ η = ½ vᵀ M v (J)."""
        return float(pin.computeKineticEnergy(self.model, self.data, q, self.v(q, eta)))

    def potential_energy(self, q: ArrayLike) -> float:
        """Gravitational potential energy (J), plus the passive springs' (:meth:`.PassiveForces.potential`)."""
        q = check_configuration(self.model, q)
        V = float(pin.computePotentialEnergy(self.model, self.data, q))
        return V if self.passive is None else V + self.passive.potential(q)
