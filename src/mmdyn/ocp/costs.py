r"""Costs of a node of the optimal-control problem, as weighted least squares.

Each cost has a residual ``r(s, u)`` (with its reference taken from the node's
:class:`NodeReference`) and weights ``w ≥ 0``; its value is ``½ Σ w_i r_i²`` and its
derivatives are the Gauss-Newton ones, ``L_s = R_sᵀ W r``, ``L_ss = R_sᵀ W R_s`` (exact
Jacobians ``R_s``, ``R_u``; for the linear residuals below Gauss-Newton is exact):

* :class:`BasePathCost` — the base pose ``[x, y, θ]`` against ``ξ_d[:3]`` (θ error wrapped);
* :class:`JointTrackingCost` — the independent joints against ``ξ_d[3:]`` (continuous
  joints wrapped);
* :class:`VelocityTrackingCost` — ``η - η_d``;
* :class:`EndEffectorCost` — a frame's world position against ``p_d`` (Pinocchio forward
  kinematics; ``R_s`` from the frame Jacobian, the base columns mapped to world-frame rates);
* :class:`TorqueRegularisation` — ``u - τ_ff`` (``τ_ff``: the reference's feed-forward torque,
  e.g. the computed torque along the reference; zero without one).

State ``s = [x, η]`` (:mod:`.state`), ``ξ = [x, y, θ, independent joints]`` are the
robot's minimal coordinates (``robot.coordinates``), read from ``x`` by
:func:`mmdyn.control.coordinate_indices`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..control.base import coordinate_indices
from ..conventions import rotate
from ..exceptions import UnsupportedOperationError
from ..simulation.coordinates import TreeCoordinates
from .errors import OCPError

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = [
    "NodeReference",
    "Cost",
    "BasePathCost",
    "JointTrackingCost",
    "VelocityTrackingCost",
    "EndEffectorCost",
    "TorqueRegularisation",
]


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


@dataclass
class NodeReference:
    """What a node tracks: minimal coordinates ``xi`` (robot.coordinates order), reduced
    velocities ``eta``, feed-forward torque ``tau`` and end-effector position ``ee`` (m);
    None: that cost has no reference (zero residual reference for torques)."""

    xi: np.ndarray | None = None
    eta: np.ndarray | None = None
    tau: np.ndarray | None = None
    ee: np.ndarray | None = None


def _weights(w: ArrayLike, n: int, what: str) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(w, dtype=float))
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise OCPError(f"{what}: need {n} finite weights ≥ 0 (or one for all), got {np.asarray(w).tolist()}")
    return arr


class Cost:
    """A weighted least-squares cost ``½ Σ w r²`` (see the module docstring)."""

    name = "cost"
    needs_u = False

    def __init__(self, weights: np.ndarray) -> None:
        self.w = weights

    def residual(
        self, s: np.ndarray, u: np.ndarray | None, ref: NodeReference
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """``(r, R_s, R_u)``: residual and its Jacobians (``R_u`` None if it does not depend on u)."""
        raise UnsupportedOperationError(
            f"{type(self).__name__} does not define residual(s, u, ref); a Cost "
            f"subclass must (see TorqueRegularisation)"
        )

    def value(self, s: np.ndarray, u: np.ndarray | None, ref: NodeReference) -> float:
        """``½ Σ w r²`` at ``(s, u)``."""
        r = self.residual(s, u, ref)[0]
        return 0.5 * float(np.dot(self.w * r, r))

    def packed(self, ref: NodeReference) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """The cost as rows ``r_k = z[c_k] - t_k`` of ``z = [s, u]`` for the compiled node
        (:func:`mmdyn.fast.pack_cost`): ``(columns c, wrap flags, weights, targets t)`` with
        ``ref``'s targets; None (the default) for a cost that is not such a selection (it is
        then evaluated by :meth:`residual`)."""
        return None


class _Selection(Cost):
    """Residual ``s[idx] - target`` (angular entries wrapped)."""

    def __init__(
        self, n: int, idx: np.ndarray, angular: np.ndarray, weights: ArrayLike, field: str, lo: int, what: str
    ) -> None:
        super().__init__(_weights(weights, len(idx), what))
        self.idx = np.asarray(idx, dtype=int)
        self.ang = np.asarray(angular, dtype=bool)
        self.field, self.lo = field, lo
        self.Rs = np.zeros((len(idx), n))
        self.Rs[np.arange(len(idx)), self.idx] = 1.0

    def residual(
        self, s: np.ndarray, u: np.ndarray | None, ref: NodeReference
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """``(r, R_s, R_u)`` (see :meth:`Cost.residual`)."""
        target = getattr(ref, self.field)
        r = s[self.idx].copy()
        if target is not None:
            r -= np.asarray(target, dtype=float)[self.lo : self.lo + len(self.idx)]
        r[self.ang] = _wrap(r[self.ang])
        return r, self.Rs, None

    def packed(self, ref: NodeReference) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """``s[idx] - target`` as packed rows (see :meth:`Cost.packed`); None if a subclass
        redefines the residual."""
        if type(self).residual is not _Selection.residual:
            return None
        target = getattr(ref, self.field)
        n = len(self.idx)
        t = np.zeros(n) if target is None else np.asarray(target, dtype=float)[self.lo : self.lo + n]
        if t.shape != (n,):
            raise OCPError(f"{type(self).__name__}: the reference's {self.field} has too few entries for {n} rows")
        return self.idx, self.ang.astype(np.int64), self.w, t


class BasePathCost(_Selection):
    """Base pose ``[x, y, θ]`` against ``ref.xi[:3]``; ``weights`` (1/m², 1/m², 1/rad²)."""

    name = "base"

    def __init__(self, robot: MobileManipulator, weights: ArrayLike = (1.0, 1.0, 1.0)) -> None:
        n = robot.nv + robot.n_eta
        super().__init__(n, [0, 1, 2], [False, False, True], weights, "xi", 0, "BasePathCost weights (x, y, θ)")


class JointTrackingCost(_Selection):
    """The independent joints (``robot.independent_joints``) against ``ref.xi[3:]``."""

    name = "joints"

    def __init__(self, robot: MobileManipulator, weights: ArrayLike = 1.0) -> None:
        n = robot.nv + robot.n_eta
        idx = coordinate_indices(robot)[3:]
        coords = TreeCoordinates(robot)
        cont = np.isin(idx, coords._jx2)
        super().__init__(n, idx, cont, weights, "xi", 3, f"JointTrackingCost weights {list(robot.independent_joints)}")


class VelocityTrackingCost(_Selection):
    """``η - ref.eta`` (``robot.eta_names`` order)."""

    name = "velocity"

    def __init__(self, robot: MobileManipulator, weights: ArrayLike = 1.0) -> None:
        nv, ne = robot.nv, robot.n_eta
        super().__init__(
            nv + ne,
            nv + np.arange(ne),
            np.zeros(ne, bool),
            weights,
            "eta",
            0,
            f"VelocityTrackingCost weights {list(robot.eta_names)}",
        )


class TorqueRegularisation(Cost):
    """``u - ref.tau`` (N·m; ``ref.tau`` None: about zero); ``weights`` 1/(N·m)²."""

    name = "torque"
    needs_u = True

    def __init__(self, robot: MobileManipulator, weights: ArrayLike = 1e-3) -> None:
        super().__init__(_weights(weights, robot.nu, f"TorqueRegularisation weights {list(robot.actuator_names)}"))
        self.n = robot.nv + robot.n_eta
        self.Ru = np.eye(robot.nu)
        self.Rs = np.zeros((robot.nu, self.n))

    def residual(
        self, s: np.ndarray, u: np.ndarray | None, ref: NodeReference
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """``(r, R_s, R_u)`` (see :meth:`Cost.residual`)."""
        r = np.asarray(u, dtype=float).copy()
        if ref.tau is not None:
            r -= ref.tau
        return r, self.Rs, self.Ru

    def packed(self, ref: NodeReference) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """``u - ref.tau`` as packed rows (see :meth:`Cost.packed`); None if a subclass
        redefines the residual."""
        if type(self).residual is not TorqueRegularisation.residual:
            return None
        nu = len(self.w)
        t = np.zeros(nu) if ref.tau is None else np.asarray(ref.tau, dtype=float)
        if t.shape != (nu,):
            raise OCPError(f"TorqueRegularisation: the reference torque needs {nu} entries, got shape {t.shape}")
        return self.n + np.arange(nu), np.zeros(nu, dtype=np.int64), self.w, t


class EndEffectorCost(Cost):
    """World position of ``frame`` (default ``"end_effector"``) against ``ref.ee`` (m)."""

    name = "end_effector"

    def __init__(self, robot: MobileManipulator, frame: str = "end_effector", weights: ArrayLike = 1.0) -> None:
        super().__init__(_weights(weights, 3, "EndEffectorCost weights (x, y, z)"))
        model = robot.model
        if not model.existFrame(frame):
            raise OCPError(f"EndEffectorCost: {robot.name} has no frame {frame!r}")
        self.robot = robot
        self.fid = model.getFrameId(frame)
        self.data = model.createData()
        self.coords = TreeCoordinates(robot)
        self.n = robot.nv + robot.n_eta

    def residual(
        self, s: np.ndarray, u: np.ndarray | None, ref: NodeReference
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """``(r, R_s, R_u)`` (see :meth:`Cost.residual`)."""
        model, data = self.robot.model, self.data
        x = s[: self.coords.nx]
        q = self.coords.to_q(x)
        pin.framesForwardKinematics(model, data, q)
        pin.computeJointJacobians(model, data, q)
        p = data.oMf[self.fid].translation.copy()
        J = pin.getFrameJacobian(model, data, self.fid, pin.LOCAL_WORLD_ALIGNED)[:3]  # d p / d(tangent q)
        # tangent q: base body twist [v_x, v_y, ω]; tree x: world rates, δq_base = R(θ)ᵀ δx_base
        Jx = J.copy()
        Jx[:, 0], Jx[:, 1] = rotate(x[2], J[:, 0], J[:, 1])
        Rs = np.zeros((3, self.n))
        Rs[:, : self.coords.nx] = Jx
        r = p if ref.ee is None else p - ref.ee
        return r, Rs, None
