r"""A discrete crocoddyl action model for mmdyn's reduced dynamics.

One node is one step of the simulator's own transition: classical RK4 on ``s = [x, η]``
with the torque held over the node's ``dt`` (zero-order hold),

.. math:: s_{k+1} = \Phi_{dt}(s_k, u_k), \qquad \ell_k = \textstyle\sum_c \tfrac12 \|r_c(s_k, u_k)\|^2_{W_c},

``Φ`` and its Jacobians ``F_s = ∂Φ/∂s``, ``F_u = ∂Φ/∂u`` — the chain rule through the four
RK4 stages of the analytic reduced-dynamics derivatives (no finite differences) — computed
by the compiled node :class:`mmdyn.fast.FastNode` when the robot has a compiled form
(crocoddyl's ``calc``/``calcDiff`` are then a thin shell: a few kernels and the Pinocchio
calls each stage needs, writing into crocoddyl's data in place, the selection and torque
costs packed into the kernels too), else by the plain path —
:class:`~mmdyn.simulation.ZOHStep` and :class:`~mmdyn.simulation.derivatives.StepDerivatives`
(``compiled=False`` takes it on any robot: the readable reference, equal to 1e-12,
``tests/test_ocp_node.py``).  With
the node's ``dt`` equal to the control period, the model's prediction is exactly the
plant's step.  Costs (:mod:`.costs`) read the node's :class:`~.costs.NodeReference`
(``model.ref``), which the MPC updates every control step.  A terminal node
(``terminal=True``) has no control and no transition; its costs are the state costs.

A step that fails at a trial point of the line search (D̄ no longer positive definite, an
overflow) is not raised through crocoddyl (which would abort the process): the trial gets a
NaN cost, which the line search rejects; a failing derivative gives NaN Jacobians, which
crocoddyl's backward pass refuses (it raises the regulariser).

Torque boxes: ``u_lb = -limits``, ``u_ub = limits`` (Box-FDDP respects them).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..fast import node_for, pack_cost, step_for
from ..simulation.derivatives import StepDerivatives
from ..simulation.step import StateRate, ZOHStep
from .costs import Cost, NodeReference
from .errors import OCPError, crocoddyl
from .state import TreeState

if TYPE_CHECKING:
    from ..robot import MobileManipulator

croc = crocoddyl()

__all__ = ["ReducedStepAction", "ReducedStepData"]


class ReducedStepData(croc.ActionDataAbstract):
    """crocoddyl's data of a :class:`ReducedStepAction` node, with the compiled node's buffers
    (``buffers``; None on the plain path) and crocoddyl's own arrays as persistent views
    (``views``: ``F_x, F_u, L_x, L_u, L_xx, L_uu, L_xu``; ``xnext_view``) that the kernels write
    into in place."""

    def __init__(self, model: ReducedStepAction) -> None:
        croc.ActionDataAbstract.__init__(self, model)
        node = model.node
        self.buffers = None if node is None else node.buffers(model.residuals)
        self.views = (self.Fx, self.Fu, self.Lx, self.Lu, self.Lxx, self.Luu, self.Lxu)
        self.xnext_view = self.xnext
        if model.terminal and node is not None:
            self.views[0][:] = np.eye(model.n)  # a terminal node's F_x (no transition), once


class ReducedStepAction(croc.ActionModelAbstract):
    """One node: ``s' = Φ_dt(s, u)`` and ``Σ costs`` (see the module docstring).

    Args:
        robot: the robot (plant model of the prediction).
        dt: the node's duration (s).
        costs: :class:`~.costs.Cost` objects (their weights are used as given).
        limits: torque box (N·m, one per actuator or one for all); None: unbounded.
        terminal: a terminal node (state costs only, no transition).
        state: a :class:`~.state.TreeState` to share (default: a new one).
        compiled: take the compiled node (:func:`mmdyn.fast.node_for`: the step, its Jacobians
            and the selection/torque costs in kernels) when the robot has one (default); False:
            the plain path (:class:`~mmdyn.simulation.derivatives.StepDerivatives` and the
            costs' own methods), the readable reference — the same numbers to 1e-12.

    The node's reference ``ref`` (:class:`~.costs.NodeReference`) is read when it is
    assigned (``model.ref = NodeReference(…)``, as the MPC does every step): assign a new
    one rather than editing its arrays in place.
    """

    def __init__(
        self,
        robot: MobileManipulator,
        dt: float,
        costs: Sequence[Cost],
        *,
        limits: ArrayLike | None = None,
        terminal: bool = False,
        state: TreeState | None = None,
        compiled: bool = True,
    ) -> None:
        state = TreeState(robot) if state is None else state
        croc.ActionModelAbstract.__init__(self, state, robot.nu, 1)
        if not (np.isfinite(dt) and dt > 0):
            raise OCPError(f"the node step dt must be a positive number of seconds, got {dt!r}")
        self.robot = robot
        self.tree_state = state
        self.dt = float(dt)
        self.terminal = bool(terminal)
        self.costs = [c for c in costs if not (terminal and c.needs_u)]
        self.step = step_for(robot, None, self.dt) or ZOHStep(StateRate(robot), self.dt)
        self.derivatives = StepDerivatives(ZOHStep(StateRate(robot), self.dt))
        #: the compiled node (None: the plain path); the costs it evaluates (packed) and the others
        self.node = node_for(robot, self.dt) if compiled else None
        empty = NodeReference()
        self._packed = [c for c in self.costs if self.node is not None and c.packed(empty) is not None]
        self._others = [c for c in self.costs if not any(c is p for p in self._packed)]
        self.residuals = sum(len(c.w) for c in self._packed)
        self._scale = 1.0
        self.ref = NodeReference()
        if limits is not None:
            lim = np.atleast_1d(np.asarray(limits, dtype=float))
            if lim.size == 1:
                lim = np.full(robot.nu, float(lim[0]))
            if lim.shape != (robot.nu,) or np.any(~(lim > 0)):
                raise OCPError(f"torque limits: need {robot.nu} values > 0 (N·m), got {np.asarray(limits).tolist()}")
            self.u_lb = -lim
            self.u_ub = lim
            self.limits = lim
        else:
            self.limits = None
        self.n = state.nx

    # -------------------------------------------------------------------- reference and scale
    @property
    def ref(self) -> NodeReference:
        """What the node tracks (:class:`~.costs.NodeReference`), read when assigned."""
        return self._ref

    @ref.setter
    def ref(self, value: NodeReference) -> None:
        self._ref = value
        self._pack()

    @property
    def scale(self) -> float:
        """The factor on every cost of the node (e.g. a heavier terminal node)."""
        return self._scale

    @scale.setter
    def scale(self, value: float) -> None:
        self._scale = float(value)
        self._pack()

    def _pack(self) -> None:
        """The packed cost's arrays (:func:`mmdyn.fast.pack_cost`) for the current reference and scale."""
        if self.node is not None:
            self._ci, self._cf = pack_cost([c.packed(self._ref) for c in self._packed], self._scale)

    # -------------------------------------------------------------------- costs
    def _cost(self, s: np.ndarray, u: np.ndarray | None, costs: Sequence[Cost] | None = None) -> float:
        total = 0.0
        for c in self.costs if costs is None else costs:
            total += c.value(s, u, self.ref)
        return self.scale * total

    def _cost_derivatives(
        self, s: np.ndarray, u: np.ndarray | None, costs: Sequence[Cost] | None = None
    ) -> tuple[np.ndarray, ...]:
        n, nu = self.n, self.nu
        Lx, Lu = np.zeros(n), np.zeros(nu)
        Lxx, Luu, Lxu = np.zeros((n, n)), np.zeros((nu, nu)), np.zeros((n, nu))
        for c in self.costs if costs is None else costs:
            r, Rs, Ru = c.residual(s, u, self.ref)
            wr = c.w * r
            Lx += Rs.T @ wr
            WRs = c.w[:, None] * Rs
            Lxx += Rs.T @ WRs
            if Ru is not None:
                Lu += Ru.T @ wr
                Luu += Ru.T @ (c.w[:, None] * Ru)
                Lxu += WRs.T @ Ru
        k = self.scale
        return k * Lx, k * Lu, k * Lxx, k * Luu, k * Lxu

    # -------------------------------------------------------------------- crocoddyl
    def calc(self, data: Any, x: np.ndarray, u: np.ndarray | None = None) -> None:
        """Next state and cost at ``(x, u)`` into ``data`` (the terminal node: cost only; crocoddyl's interface)."""
        s = np.asarray(x, dtype=float)
        node, b = self.node, getattr(data, "buffers", None)
        if b is not None and b.node is not node:  # another node's data (another dt): the plain path
            b = None
        if u is None or self.terminal:
            try:  # (as a running node: never raise through crocoddyl, a NaN cost instead)
                if node is None or b is None:
                    data.xnext = s
                    with np.errstate(all="ignore"):
                        data.cost = self._cost(s, None)
                else:
                    v = data.views
                    cost = node.terminal(s, self._ci, self._cf, v[2], v[4], False)
                    data.xnext_view[:] = s
                    if self._others:
                        with np.errstate(all="ignore"):
                            cost += self._cost(s, None, self._others)
                    data.cost = cost
            except Exception:  # noqa: BLE001 — a user's cost that raises: the trial is rejected
                data.cost = np.nan
            return
        u = np.asarray(u, dtype=float)
        try:
            if node is None or b is None:
                with np.errstate(all="ignore"):
                    data.xnext = self.step(s, u)
                    data.cost = self._cost(s, u)
                return
            cost = node.value(b, s, u, data.xnext_view, self._ci, self._cf)  # (kernels raise no FP warnings)
            if self._others and cost == cost:
                with np.errstate(all="ignore"):
                    cost += self._cost(s, u, self._others)
        except Exception:  # noqa: BLE001 — never raise through crocoddyl (it aborts): reject the trial
            cost = np.nan
        if cost != cost:
            data.xnext = s
        data.cost = cost  # a NaN cost: crocoddyl's line search rejects it and tries a shorter step

    def calcDiff(self, data: Any, x: np.ndarray, u: np.ndarray | None = None) -> None:
        """The step's and the cost's derivatives at ``(x, u)`` into ``data`` (crocoddyl's interface)."""
        s = np.asarray(x, dtype=float)
        node, b = self.node, getattr(data, "buffers", None)
        if b is not None and b.node is not node:  # another node's data (another dt): the plain path
            b = None
        if u is None or self.terminal:
            try:  # (as a running node: a failing derivative gives NaN, which crocoddyl refuses)
                if node is None or b is None:
                    data.Fx = np.eye(self.n)
                    with np.errstate(all="ignore"):
                        Lx, _, Lxx, _, _ = self._cost_derivatives(s, None)
                    data.Lx, data.Lxx = Lx, Lxx
                else:  # (F_x = I was written once, by the data)
                    v = data.views
                    node.terminal(s, self._ci, self._cf, v[2], v[4], True)
                    if self._others:
                        with np.errstate(all="ignore"):
                            Lx, _, Lxx, _, _ = self._cost_derivatives(s, None, self._others)
                        v[2][:] += Lx
                        v[4][:] += Lxx
            except Exception:  # noqa: BLE001 — a user's cost that raises: NaN derivatives
                data.Lx = np.full(self.n, np.nan)
                data.Lxx = np.full((self.n, self.n), np.nan)
            return
        u = np.asarray(u, dtype=float)
        try:
            if node is None or b is None:
                with np.errstate(all="ignore"):
                    J = self.derivatives(s, u)
                    data.Fx, data.Fu = J.ds, J.dtau
                    data.Lx, data.Lu, data.Lxx, data.Luu, data.Lxu = self._cost_derivatives(s, u)
                return
            v = data.views
            ok = node.jacobians(b, s, u, v, self._ci, self._cf)
            if ok and self._others:
                with np.errstate(all="ignore"):
                    for view, add in zip(v[2:], self._cost_derivatives(s, u, self._others)):
                        view[:] += add
        except Exception:  # noqa: BLE001 — never raise through crocoddyl: NaN makes its backward pass fail
            ok = False
        if not ok:
            data.Fx = np.full((self.n, self.n), np.nan)
            data.Fu = np.full((self.n, self.nu), np.nan)

    def createData(self) -> Any:
        """crocoddyl's data object for this action (:class:`ReducedStepData`)."""
        return ReducedStepData(self)
