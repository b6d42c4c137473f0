r"""Physically consistent estimates: every body's pseudo-inertia positive semidefinite (an SDP).

A least-squares β (:mod:`.estimate`) may be one that **no** mass distribution produces:
the bodies' parameters it stands for would need a negative mass, or an inertia that breaks
the triangle inequality.  The consistent estimate solves, over the full π (every body's 10
parameters and the optional ones),

.. math::

    \min_\pi \; \lVert R\,E\,\pi - z \rVert^2
      + \sum_i \Bigl(\frac{\pi_i - \pi_{0,i}}{\sigma_\mathrm{prior}\, s_i}\Bigr)^2
    \quad\text{s.t.}\quad J_k(\pi) \succeq 0 \;\; \forall k, \qquad
    \text{armature, friction} \ge 0,

with ``R, z`` the whitened least-squares system compressed by QR (``‖W̃₁β − ỹ‖² =
‖Rβ − z‖² + c``: r rows, however long the log), ``E`` the base-parameter map
(:mod:`.base`), ``J_k`` body k's pseudo-inertia (:func:`~.parameters.pseudo_inertia`) and
the URDF's values ``π₀`` as a Gaussian **prior** of relative standard deviation
``σ_prior`` (default 1: ±100 % of each body's scale ``s_i`` — its URDF mass ``m_k``
(at least 0.1 kg) for the mass, ``m_k · 0.1 m`` for first moments, ``m_k · (0.1 m)²`` for
inertias, the nominal value or 1 for the optional parameters).  Since the data term is
whitened, the two terms are in the same units (log-likelihoods): the prior decides only
the directions the data do not (the non-identifiable combinations), and pulls the rest
negligibly for a weak prior.  Solved with cvxpy (Clarabel; SCS if Clarabel fails).

:func:`realisable` answers whether some physical π gives a β exactly (the SDP's feasibility
problem ``E π = β, J_k ⪰ 0``): a plain least-squares β from a short or noisy log can fail it.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import IdentificationError
from ..inertial.parameters import ParameterLayout
from ..optional import require
from .base import BaseParameters
from .estimate import Fit

__all__ = ["ConsistentEstimate", "consistent_estimate", "realisable", "parameter_scales"]

#: the length scale of the prior's first moments and inertias (m)
LENGTH_SCALE = 0.1
#: the smallest mass scale of a body (kg)
MASS_SCALE = 0.1


@dataclass(frozen=True)
class ConsistentEstimate:
    """The SDP's answer."""

    pi: np.ndarray  #: the full parameter vector, every body physical
    beta: np.ndarray  #: its base parameters E π
    status: str  #: the solver's status
    solver: str  #: which solver answered
    min_eigenvalue: np.ndarray  #: per body, the smallest eigenvalue of its pseudo-inertia
    prior_std: float  #: σ_prior


def parameter_scales(layout: ParameterLayout) -> np.ndarray:
    """The prior's scale ``s_i`` of every parameter (module docstring)."""
    s = np.ones(layout.n)
    nom = layout.nominal
    for k in range(len(layout.bodies)):
        m = max(abs(float(nom[10 * k])), MASS_SCALE)
        s[10 * k] = m
        s[10 * k + 1 : 10 * k + 4] = m * LENGTH_SCALE
        s[10 * k + 4 : 10 * k + 10] = m * LENGTH_SCALE**2
    for i in range(layout.n_inertial, layout.n):
        s[i] = max(abs(float(nom[i])), 1.0) if layout.kinds[i] not in ("armature",) else max(abs(float(nom[i])), 1e-3)
    return s


def _pseudo_expr(cp: Any, p: Any) -> Any:
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = (p[i] for i in range(10))
    tr = 0.5 * (ixx + iyy + izz)
    return cp.bmat(
        [
            [tr - ixx, -ixy, -ixz, hx],
            [-ixy, tr - iyy, -iyz, hy],
            [-ixz, -iyz, tr - izz, hz],
            [hx, hy, hz, m],
        ]
    )


def _constraints(cp: Any, pi: Any, layout: ParameterLayout) -> list[Any]:
    cons = []
    for k in range(len(layout.bodies)):
        J = _pseudo_expr(cp, pi[10 * k : 10 * k + 10])
        cons.append(0.5 * (J + J.T) >> 0)
    for i, kind in enumerate(layout.kinds):
        if kind in ("armature", "viscous", "coulomb", "stiffness", "damping"):
            cons.append(pi[i] >= 0)
    return cons


def _solve(cp: Any, problem: Any) -> str:
    last: Exception | None = None
    for solver in ("CLARABEL", "SCS"):
        if solver not in cp.installed_solvers():
            continue
        try:
            with warnings.catch_warnings():  # "solution may be inaccurate": the status says it
                warnings.simplefilter("ignore", UserWarning)
                problem.solve(solver=solver)
            if problem.status in ("optimal", "optimal_inaccurate", "infeasible", "infeasible_inaccurate"):
                return solver
        except cp.error.SolverError as exc:
            last = exc
    raise IdentificationError(
        f"the consistent estimate's SDP was not solved ({last or problem.status}); check that Clarabel or SCS is "
        f"installed (pip install 'mmdyn[identify]')"
    )


def consistent_estimate(
    fit: Fit, bp: BaseParameters, layout: ParameterLayout, *, prior_std: float = 1.0
) -> ConsistentEstimate:
    """The physically consistent estimate (module docstring) from a least-squares ``fit``."""
    cp = require("cvxpy", feature="the physically consistent estimate (SDP)", extra="identify")
    from ..inertial.parameters import pseudo_inertia

    if not (np.isfinite(prior_std) and prior_std > 0):
        raise IdentificationError(f"prior_std={prior_std!r}: give the prior's relative standard deviation, > 0")
    n = layout.n
    scales = parameter_scales(layout)
    pi0 = layout.nominal
    pi = cp.Variable(n)
    rows = max(fit.n_rows, 1)
    data = cp.sum_squares(fit.R @ (bp.E @ pi) - fit.z)
    prior = cp.sum_squares(cp.multiply(1.0 / (prior_std * scales), pi - pi0))
    problem = cp.Problem(cp.Minimize((data + prior) / rows), _constraints(cp, pi, layout))
    solver = _solve(cp, problem)
    if pi.value is None or problem.status.startswith("infeasible"):
        raise IdentificationError(f"the consistent estimate's SDP: {problem.status} ({solver})")
    value = np.asarray(pi.value, dtype=float)
    mins = np.array(
        [np.linalg.eigvalsh(pseudo_inertia(value[10 * k : 10 * k + 10]))[0] for k in range(len(layout.bodies))]
    )
    return ConsistentEstimate(value, bp.E @ value, str(problem.status), solver, mins, float(prior_std))


def realisable(
    bp: BaseParameters, layout: ParameterLayout, beta: np.ndarray, std: np.ndarray | None = None, *, tol: float = 1e-6
) -> tuple[bool, float]:
    """Whether some physical π has ``E π = β`` (every pseudo-inertia PSD, friction and armature
    ≥ 0), and how far the nearest physical β is: ``d = min over physical π of
    max_i |(E π − β)_i| / std_i`` (``std``: β's standard deviations; default ``max(|β|, 1e-6)``).
    Realisable iff ``d ≤ tol`` (the SDP's feasibility problem, solved as a distance so that
    the answer does not hang on a solver's "inaccurate" status)."""
    cp = require("cvxpy", feature="the physical feasibility check (SDP)", extra="identify")
    beta = np.asarray(beta, dtype=float)
    scale = np.maximum(np.abs(beta), 1e-6) if std is None else np.maximum(np.asarray(std, dtype=float), 1e-12)
    pi = cp.Variable(layout.n)
    t = cp.Variable()
    gap = cp.multiply(1.0 / scale, bp.E @ pi - beta)
    problem = cp.Problem(cp.Minimize(t), [gap <= t, -gap <= t, *_constraints(cp, pi, layout)])
    _solve(cp, problem)
    if pi.value is None:
        raise IdentificationError(f"the physical feasibility check did not solve ({problem.status})")
    d = float(np.max(np.abs((bp.E @ np.asarray(pi.value) - beta) / scale)))
    return d <= tol, d
