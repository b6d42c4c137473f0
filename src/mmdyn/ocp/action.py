r"""A discrete crocoddyl action model for mmdyn's reduced dynamics.

One node is one step of the simulator's own transition: classical RK4 on ``s = [x, η]``
with the torque held over the node's ``dt`` (zero-order hold),

.. math:: s_{k+1} = \Phi_{dt}(s_k, u_k), \qquad \ell_k = \textstyle\sum_c \tfrac12 \|r_c(s_k, u_k)\|^2_{W_c},

``Φ`` computed by :class:`~mmdyn.fast.FastZOHStep` (or :class:`~mmdyn.simulation.ZOHStep`
for a robot without a compiled form) and its Jacobians ``F_s = ∂Φ/∂s``, ``F_u = ∂Φ/∂u`` by
:class:`~mmdyn.simulation.derivatives.StepDerivatives` — the chain rule through the four
RK4 stages of the analytic reduced-dynamics derivatives (no finite differences).  With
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

from ..fast import step_for as fast_step_for
from ..simulation.derivatives import StepDerivatives
from ..simulation.step import StateRate, ZOHStep
from .costs import Cost, NodeReference
from .errors import OCPError, crocoddyl
from .state import TreeState

if TYPE_CHECKING:
    from ..robot import MobileManipulator

croc = crocoddyl()

__all__ = ["ReducedStepAction"]


class ReducedStepAction(croc.ActionModelAbstract):
    """One node: ``s' = Φ_dt(s, u)`` and ``Σ costs`` (see the module docstring).

    Args:
        robot: the robot (plant model of the prediction).
        dt: the node's duration (s).
        costs: :class:`~.costs.Cost` objects (their weights are used as given).
        limits: torque box (N·m, one per actuator or one for all); None: unbounded.
        terminal: a terminal node (state costs only, no transition).
        state: a :class:`~.state.TreeState` to share (default: a new one).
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
        self.ref = NodeReference()
        self.scale = 1.0  # multiplies every cost of the node (e.g. a heavier terminal node)
        self.step = fast_step_for(robot, None, self.dt) or ZOHStep(StateRate(robot), self.dt)
        self.derivatives = StepDerivatives(ZOHStep(StateRate(robot), self.dt))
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

    # -------------------------------------------------------------------- costs
    def _cost(self, s: np.ndarray, u: np.ndarray | None) -> float:
        total = 0.0
        for c in self.costs:
            total += c.value(s, u, self.ref)
        return self.scale * total

    def _cost_derivatives(self, s: np.ndarray, u: np.ndarray | None) -> tuple[np.ndarray, ...]:
        n, nu = self.n, self.nu
        Lx, Lu = np.zeros(n), np.zeros(nu)
        Lxx, Luu, Lxu = np.zeros((n, n)), np.zeros((nu, nu)), np.zeros((n, nu))
        for c in self.costs:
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
        if u is None or self.terminal:
            data.xnext = s
            data.cost = self._cost(s, None)
            return
        u = np.asarray(u, dtype=float)
        try:
            with np.errstate(all="ignore"):
                data.xnext = self.step(s, u)
                data.cost = self._cost(s, u)
        except Exception:  # noqa: BLE001 — never raise through crocoddyl (it aborts): reject the trial
            data.xnext = s
            data.cost = np.nan  # crocoddyl's line search rejects a NaN cost and tries a shorter step

    def calcDiff(self, data: Any, x: np.ndarray, u: np.ndarray | None = None) -> None:
        """The step's and the cost's derivatives at ``(x, u)`` into ``data`` (crocoddyl's interface)."""
        s = np.asarray(x, dtype=float)
        if u is None or self.terminal:
            Lx, _, Lxx, _, _ = self._cost_derivatives(s, None)
            data.Lx, data.Lxx = Lx, Lxx
            data.Fx = np.eye(self.n)
            return
        u = np.asarray(u, dtype=float)
        try:
            with np.errstate(all="ignore"):
                J = self.derivatives(s, u)
                data.Fx, data.Fu = J.ds, J.dtau
                data.Lx, data.Lu, data.Lxx, data.Luu, data.Lxu = self._cost_derivatives(s, u)
        except Exception:  # noqa: BLE001 — never raise through crocoddyl: NaN makes its backward pass fail
            data.Fx = np.full((self.n, self.n), np.nan)
            data.Fu = np.full((self.n, self.nu), np.nan)

    def createData(self) -> Any:
        """crocoddyl's data object for this action."""
        return croc.ActionDataAbstract(self)
