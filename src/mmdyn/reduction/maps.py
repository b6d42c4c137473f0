r"""Velocity maps ``v = S(q) η`` and their composition.

A mobile manipulator's Pinocchio tree has more velocity coordinates ``v`` (``nv``) than
the robot has independent velocities ``η``: the wheels roll without slipping, a
differential base cannot move sideways, a parallelogram's passive joints follow the
motors.  Each :class:`VelocityMap` is one such block: it drives the tree velocities
``v[v_idx]`` from its own reduced velocities, and knows the constraint rows ``A`` those
velocities satisfy (``A S = 0``).  :class:`Reduction` stacks blocks into the robot's

.. math::

    v = S(q)\,\eta, \qquad \dot v = S(q)\,\dot\eta + \dot S(q, \eta)\,\eta,
    \qquad A(q)\,S(q) = 0 .

Blocks available: :class:`JointIdentity` (free joints), :class:`LinearCoupling`
(constant closed-loop coupling, e.g. a parallelogram) and, in :mod:`.wheels`,
:class:`~.wheels.DifferentialDrive`, :class:`~.wheels.SkidSteer`, :class:`~.wheels.OmniDrive`,
:class:`~.wheels.SwedishDrive` and :class:`~.wheels.PlanarBase`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence

import numpy as np

from ..exceptions import DimensionError, MmdynError

__all__ = ["VelocityMap", "JointIdentity", "LinearCoupling", "Reduction"]


class VelocityMap(ABC):
    """One block of ``v = S(q) η``.

    Attributes:
        names: names of this block's reduced velocities (its columns of S).
        units: their SI units.
        v_idx: indices of the full-tree velocity vector that this block drives (its rows).
        joints: for each column, the independent joint it is the rate of, or None
            (base velocities); :class:`Reduction` orders columns by it.
        constant: True if S does not depend on q (then Ṡ = 0).
    """

    names: tuple[str, ...]
    units: tuple[str, ...]
    v_idx: np.ndarray
    joints: tuple[str | None, ...]
    constant: bool = True

    @property
    def n_eta(self) -> int:
        """Number of reduced velocities of this block (columns of :meth:`S`)."""
        return len(self.names)

    @abstractmethod
    def S(self, q: np.ndarray) -> np.ndarray:
        """The block of S: shape ``(len(v_idx), n_eta)``."""

    def Sdot(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """dS/dt along ``v = S η`` (same shape as :meth:`S`); zero for constant maps."""
        return np.zeros((len(self.v_idx), self.n_eta))

    @abstractmethod
    def constraints(self, q: np.ndarray) -> np.ndarray:
        """Constraint rows ``A_b`` on ``v[v_idx]``, ``A_b S_b = 0``: shape ``(k, len(v_idx))``."""

    def dS_dq(self, q: np.ndarray) -> dict[int, np.ndarray] | None:
        """∂S_b/∂q along the tree's tangent directions (``pinocchio.integrate(model, q, ε e_j)``).

        Returns ``{j: ∂S_b/∂q_j}`` for the tree velocity indices ``j`` that S_b depends on
        (each the shape of :meth:`S`; absent directions are zero): ``{}`` for a constant
        map.  ``None`` means "no analytic form": :mod:`.derivatives` then takes a central
        finite difference on the manifold.
        """
        return {} if self.constant else None

    def dSdot_eta(self, q: np.ndarray, eta: np.ndarray) -> tuple[dict[int, np.ndarray], np.ndarray] | None:
        """Derivatives of ``c_b = Ṡ_b(q, η_b) η_b`` (``eta``: this block's η_b).

        Returns ``({j: ∂c_b/∂q_j}, ∂c_b/∂η_b)``: vectors of length ``len(v_idx)`` for the
        tangent directions ``j`` c_b depends on, and a ``(len(v_idx), n_eta)`` array.
        Zero for a constant map; ``None``: no analytic form (finite difference, as
        :meth:`dS_dq`).
        """
        if self.constant:
            return {}, np.zeros((len(self.v_idx), self.n_eta))
        return None


class JointIdentity(VelocityMap):
    """Independent joints: their velocities are reduced velocities as they are."""

    def __init__(self, joint_names: Sequence[str], v_idx: Sequence[int], units: Sequence[str]) -> None:
        self.names = tuple(joint_names)
        self.joints = tuple(joint_names)
        self.units = tuple(units)
        self.v_idx = np.asarray(v_idx, dtype=int)
        if not (len(self.names) == len(self.v_idx) == len(self.units)):
            raise DimensionError("JointIdentity: names, v_idx and units must have the same length")
        self._S = np.eye(len(self.v_idx))

    def S(self, q: np.ndarray) -> np.ndarray:
        """The constant block (see :meth:`VelocityMap.S`)."""
        return self._S

    def constraints(self, q: np.ndarray) -> np.ndarray:
        """The constraint rows (see :meth:`VelocityMap.constraints`)."""
        return np.zeros((0, len(self.v_idx)))


class LinearCoupling(VelocityMap):
    r"""Closed-loop joints that follow independent ones through a constant linear map.

    With independent joint angles :math:`\vartheta` and dependent ones
    :math:`\theta_{dep} = G\,\vartheta + c`, the block is

    .. math:: S = \begin{bmatrix} I \\ G \end{bmatrix}, \quad \dot S = 0,
              \quad A = \begin{bmatrix} -G & I \end{bmatrix}.

    For the omni arm, ``G`` maps ``(q1, q2)`` to the passive joints
    ``link3_joint = q1 - q2`` and ``link4_joint = q2 - q1``, and the reduced inertia
    ``Sᵀ M S`` is the parallelogram's ``Gᵀ M G``.  (Pinocchio's mimic joints take a single
    primary joint, and its Coriolis matrix is wrong with them: hence this map.)
    """

    def __init__(
        self,
        independent: Sequence[str],
        dependent: Sequence[str],
        gains: np.ndarray,
        v_idx_independent: Sequence[int],
        v_idx_dependent: Sequence[int],
        offsets: Sequence[float] | None = None,
        q_idx_independent: Sequence[int] | None = None,
        q_idx_dependent: Sequence[int] | None = None,
    ) -> None:
        self.names = tuple(independent)
        self.joints = tuple(independent)
        self.dependent = tuple(dependent)
        self.units = ("rad/s",) * len(self.names)
        self.G = np.asarray(gains, dtype=float)
        if self.G.shape != (len(dependent), len(independent)):
            raise DimensionError(
                f"LinearCoupling: gains must have shape ({len(dependent)}, {len(independent)}), got {self.G.shape}"
            )
        self.offsets = np.zeros(len(dependent)) if offsets is None else np.asarray(offsets, dtype=float)
        self.v_idx = np.concatenate([np.asarray(v_idx_independent, int), np.asarray(v_idx_dependent, int)])
        self.q_idx_independent = None if q_idx_independent is None else np.asarray(q_idx_independent, int)
        self.q_idx_dependent = None if q_idx_dependent is None else np.asarray(q_idx_dependent, int)
        self._S = np.vstack([np.eye(len(independent)), self.G])
        self._A = np.hstack([-self.G, np.eye(len(dependent))])

    def S(self, q: np.ndarray) -> np.ndarray:
        """The constant block (see :meth:`VelocityMap.S`)."""
        return self._S

    def constraints(self, q: np.ndarray) -> np.ndarray:
        """The constraint rows (see :meth:`VelocityMap.constraints`)."""
        return self._A

    def close(self, q: np.ndarray) -> np.ndarray:
        """``q`` with the dependent joint angles set from the independent ones (a copy)."""
        if self.q_idx_independent is None or self.q_idx_dependent is None:
            raise MmdynError("LinearCoupling.close needs the joints' configuration indices")
        q = np.array(q, dtype=float)
        q[self.q_idx_dependent] = self.G @ q[self.q_idx_independent] + self.offsets
        return q


class Reduction:
    """The robot's ``v = S(q) η``: velocity-map blocks stacked into one S.

    Columns (η) are ordered: base blocks first (columns with no joint), then the
    independent joints in ``joint_order`` (the description's document order).  Every
    tree velocity index must be driven by exactly one block.
    """

    def __init__(self, nv: int, maps: Sequence[VelocityMap], joint_order: Sequence[str] = ()) -> None:
        self.nv = nv
        self.maps = tuple(maps)
        rows = np.concatenate([m.v_idx for m in self.maps]) if self.maps else np.zeros(0, int)
        counts = np.bincount(rows, minlength=nv)
        if np.any(counts != 1):
            raise MmdynError(
                f"velocity maps must drive every tree velocity exactly once; "
                f"undriven indices {np.flatnonzero(counts == 0).tolist()}, "
                f"driven twice {np.flatnonzero(counts > 1).tolist()}"
            )
        order = {name: i for i, name in enumerate(joint_order)}
        cols = [(m_i, c) for m_i, m in enumerate(self.maps) for c in range(m.n_eta)]

        def key(mc: tuple[int, int]) -> tuple[int, ...]:
            m_i, c = mc
            joint = self.maps[m_i].joints[c]
            return (0, m_i, c) if joint is None else (1, order.get(joint, len(order)), m_i, c)

        cols.sort(key=key)
        self._eta_idx = [np.zeros(m.n_eta, dtype=int) for m in self.maps]
        names, units = [], []
        for e, (m_i, c) in enumerate(cols):
            self._eta_idx[m_i][c] = e
            names.append(self.maps[m_i].names[c])
            units.append(self.maps[m_i].units[c])
        self.names = tuple(names)
        self.units = tuple(units)
        self.n_eta = len(names)
        #: each map's block of S as an ``np.ix_`` index, made once (S is assembled at every step)
        self._blocks = [np.ix_(m.v_idx, cols) for m, cols in zip(self.maps, self._eta_idx)]
        self.constant = all(m.constant for m in self.maps)
        self._S_const = self._assemble(lambda m, cols: m.S(None)) if self.constant else None  # type: ignore[arg-type]

    def _assemble(self, block: Callable[[VelocityMap, np.ndarray], np.ndarray]) -> np.ndarray:
        """Scatter ``block(map, its η columns)`` of every map into an (nv, n_eta) array."""
        out = np.zeros((self.nv, self.n_eta))
        for m, cols, where in zip(self.maps, self._eta_idx, self._blocks):
            out[where] = block(m, cols)
        return out

    def eta_slice(self, vmap: VelocityMap) -> np.ndarray:
        """The η indices of ``vmap``'s columns."""
        return self._eta_idx[self.maps.index(vmap)]

    def S(self, q: np.ndarray) -> np.ndarray:
        """S(q), shape (nv, n_eta)."""
        if self._S_const is not None:
            return self._S_const
        return self._assemble(lambda m, cols: m.S(q))

    def Sdot(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Ṡ(q, η) = dS/dt along v = S(q) η, shape (nv, n_eta)."""
        if self.constant:
            return np.zeros((self.nv, self.n_eta))
        return self._assemble(lambda m, cols: m.Sdot(q, eta[cols]))

    def Sdot_eta(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Ṡ(q, η) η, shape (nv,): the acceleration v̇ has when η̇ = 0."""
        if self.constant:
            return np.zeros(self.nv)
        return self.Sdot(q, eta) @ eta

    def A(self, q: np.ndarray) -> np.ndarray:
        """The constraint matrix A(q) (rows: rolling, no-side-slip, loop closure), A S = 0."""
        blocks = [(m, m.constraints(q)) for m in self.maps]
        out = np.zeros((sum(b.shape[0] for _, b in blocks), self.nv))
        r = 0
        for m, b in blocks:
            out[r : r + b.shape[0], m.v_idx] = b
            r += b.shape[0]
        return out
