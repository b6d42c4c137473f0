r"""Base parameters: the combinations of π that joint torques can tell, found numerically.

Many columns of the reduced regressor are zero (a wheel's inertia about axes it never turns
about; the base's vertical moment, on a planar floor) or combinations of others (a link's
mass shows only together with the first moments of the bodies above it).  Stacking W over a
rich random sample of states (:func:`base_parameters`: configurations over the joints'
ranges, velocities and accelerations drawn at random, seeded) and taking the QR
decomposition with column pivoting of the column-normalised stack,
``W D⁻¹ Π = Q [R₁₁ R₁₂]``, gives the rank r (the diagonal of R above ``tol`` times its
first entry), the r independent columns (``Π``'s first r) and the dependent ones, with

.. math:: W \pi = W_1 \beta, \qquad \beta = \pi_1 + K \pi_2, \quad
          K = D_1^{-1} R_{11}^{-1} R_{12} D_2,

so ``β`` (r numbers) is all the torques can tell of π; each is printed with its names
(``mx_link2 + 0.3 m_link3``).  The rank is a property of the robot's structure (it holds
for every trajectory rich enough); an actual trajectory may excite fewer directions
(the condition number of its stacked ``W₁``, :mod:`.excitation`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import IdentificationError
from ..inertial.regressor import ReducedRegressor, regressor_for
from ..optional import require

__all__ = ["BaseParameters", "base_parameters", "from_stack", "random_sample", "RANK_TOLERANCE"]

#: a column is independent when its part outside the span of the columns before it (each
#: column scaled to unit norm) is above this fraction of the first pivot
RANK_TOLERANCE = 1e-8
#: coefficients of K below this (relative to the largest of their row) are dropped in the names
NAME_TOLERANCE = 1e-9


def _coefficient(c: float) -> str:
    if abs(c - 1.0) < 1e-9:
        return ""
    if abs(c + 1.0) < 1e-9:
        return "-"
    return f"{c:.4g} "


@dataclass(frozen=True)
class BaseParameters:
    """The identifiable combinations β = E π of a regressor's parameters π.

    Attributes:
        rank: how many there are (r).
        independent: π's columns kept (W₁ = W[:, independent]), in pivot order.
        dependent: the other columns (in pivot order).
        K: (r, n − r): β = π[independent] + K π[dependent].
        E: (r, n): β = E π.
        names: each β as its expression in π's names.
        parameter_names: π's names.
        pivots: ``|R_ii|`` of the column-normalised QR, relative to the first (the rank's margin).
    """

    rank: int
    independent: np.ndarray
    dependent: np.ndarray
    K: np.ndarray
    E: np.ndarray
    names: tuple[str, ...]
    parameter_names: tuple[str, ...]
    pivots: np.ndarray

    def beta(self, pi: np.ndarray) -> np.ndarray:
        """β = E π: the base parameters of a full parameter vector π."""
        return self.E @ np.asarray(pi, dtype=float)

    def reduce(self, W: np.ndarray) -> np.ndarray:
        """W₁ = W[:, independent]: the columns whose coefficients are β (W π = W₁ β)."""
        return np.asarray(W)[..., self.independent]

    def lift(self, beta: np.ndarray) -> np.ndarray:
        """A full π with ``E π = β``: β on the independent columns, zero on the dependent ones
        (one of many; physically meaningful π come from :mod:`.consistent`)."""
        pi = np.zeros(len(self.parameter_names))
        pi[self.independent] = beta
        return pi

    def table(self, values: np.ndarray | None = None, std: np.ndarray | None = None) -> str:
        """The base parameters, one a line (with values and standard deviations if given)."""
        lines = [f"{self.rank} base parameters (of {len(self.parameter_names)}):"]
        width = len(str(self.rank))
        for k, name in enumerate(self.names):
            tail = ""
            if values is not None:
                tail = f"  = {values[k]:.6g}" + (f" ± {std[k]:.2g}" if std is not None else "")
            lines.append(f"  β{k + 1:<{width}} {name}{tail}")
        return "\n".join(lines)


def random_sample(
    robot: Any, n_samples: int, *, seed: int = 0, velocity_scale: float = 1.0, acceleration_scale: float = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n_samples`` seeded random states ``(q, η, η̇)``: configurations over the joints'
    ranges (:meth:`~mmdyn.MobileManipulator.random_state`), η and η̇ normal."""
    rng = np.random.default_rng(seed)
    qs, etas, eds = [], [], []
    for _ in range(n_samples):
        q, eta = robot.random_state(rng, velocity_scale=velocity_scale)
        qs.append(q)
        etas.append(eta)
        eds.append(acceleration_scale * rng.standard_normal(robot.n_eta))
    return np.array(qs), np.array(etas), np.array(eds)


def _name(names: tuple[str, ...], lead: int, dependent: np.ndarray, row: np.ndarray) -> str:
    text = names[lead]
    scale = max(1.0, float(np.max(np.abs(row)))) if row.size else 1.0
    for j, c in sorted(zip(dependent, row), key=lambda jc: int(jc[0])):  # in π's order
        if abs(c) <= NAME_TOLERANCE * scale:
            continue
        coef = _coefficient(abs(c))
        text += f" {'-' if c < 0 else '+'} {coef}{names[j]}"
    return text


def base_parameters(
    robot_or_regressor: Any,
    *,
    n_samples: int | None = None,
    seed: int = 0,
    tol: float = RANK_TOLERANCE,
    **options: bool,
) -> BaseParameters:
    """The base parameters of a robot's reduced regressor (see the module docstring).

    Args:
        robot_or_regressor: a :class:`~mmdyn.MobileManipulator` (its regressor with
            ``options``: ``friction``, ``armature``, ``offsets``, ``springs``) or a
            :class:`~.regressor.ReducedRegressor`.
        n_samples: random states stacked (default: enough for 4 rows per column, ≥ 20).
        seed: the sample's seed.
        tol: the rank tolerance (:data:`RANK_TOLERANCE`).
    """
    reg = (
        robot_or_regressor
        if isinstance(robot_or_regressor, ReducedRegressor)
        else regressor_for(robot_or_regressor, **options)
    )
    if not (np.isfinite(tol) and 0 < tol < 1):
        raise IdentificationError(f"base_parameters: tol={tol!r}: give a number in (0, 1), e.g. {RANK_TOLERANCE:g}")
    robot = reg.robot
    n = reg.n
    if n_samples is None:
        n_samples = max(20, int(np.ceil(4 * n / max(robot.n_eta, 1))))
    W, _ = reg.stack(*random_sample(robot, int(n_samples), seed=seed))
    return from_stack(W, reg.names, tol=tol)


def from_stack(W: np.ndarray, names: tuple[str, ...], *, tol: float = RANK_TOLERANCE) -> BaseParameters:
    """The base parameters of a stacked regressor ``W`` (rows: samples; columns: ``names``)."""
    linalg = require("scipy.linalg", feature="base parameters (pivoted QR)", extra="identify")
    W = np.asarray(W, dtype=float)
    n = W.shape[1]
    norms = np.linalg.norm(W, axis=0)
    live = norms > 0
    scale = np.where(live, norms, 1.0)
    Ws = W / scale
    _, R, perm = linalg.qr(Ws, mode="economic", pivoting=True)
    diag = np.abs(np.diag(R))
    first = diag[0] if diag.size and diag[0] > 0 else 1.0
    rank = int(np.sum(diag > tol * first)) if np.any(live) else 0
    rank = min(rank, int(np.sum(live)))
    if rank == 0:
        raise IdentificationError("base parameters: the regressor is zero on the sample: nothing moves any parameter")
    ind, dep = perm[:rank], perm[rank:]
    Ks = linalg.solve_triangular(R[:rank, :rank], R[:rank, rank:]) if dep.size else np.zeros((rank, 0))
    K = Ks / scale[ind][:, None] * scale[dep][None, :]
    K[np.abs(K) < 1e-13 * max(1.0, float(np.abs(K).max(initial=0.0)))] = 0.0
    E = np.zeros((rank, n))
    E[np.arange(rank), ind] = 1.0
    E[:, dep] = K
    # names in column order of the independent parameters (readable: mass of link1 before link2)
    order = np.argsort(ind, kind="stable")
    ind, K, E = ind[order], K[order], E[order]
    labels = tuple(_name(tuple(names), int(i), dep, K[k]) for k, i in enumerate(ind))
    return BaseParameters(
        rank=rank,
        independent=ind,
        dependent=dep,
        K=K,
        E=E,
        names=labels,
        parameter_names=tuple(names),
        pivots=diag / first,
    )
