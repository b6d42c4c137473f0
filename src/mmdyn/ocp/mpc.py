r"""Receding-horizon control (MPC) on the reduced dynamics, as an mmdyn controller.

:class:`MPCController` is a :class:`~mmdyn.control.Controller`: ``simulate(robot, mpc, …)``
calls it every control period ``dt`` with the measured ``(q, η)``; it re-solves a
box-constrained optimal-control problem over the next ``horizon`` nodes and applies the
first torque, held over the period (the simulator's zero-order hold).

The problem (crocoddyl ``ShootingProblem``, solved by ``SolverBoxFDDP``):

* nodes: the first of duration ``dt`` (the control period: its prediction is exactly the
  plant's step), then ``horizon - 1`` nodes of ``node_dt`` (a longer look-ahead for the
  same work), and a terminal node; node ``k`` at time ``t + t_k`` tracks the reference
  there (:class:`~.costs.NodeReference`: ``ξ_d``, ``η_d`` and the feed-forward torque
  ``τ_ff``, the computed torque along the reference, clipped to the box);
* transition: :class:`~.action.ReducedStepAction` (RK4 + ZOH, analytic Jacobians; the
  compiled node :class:`mmdyn.fast.FastNode` when the robot has one);
* costs: :class:`~.costs.BasePathCost`, :class:`~.costs.JointTrackingCost`,
  :class:`~.costs.VelocityTrackingCost`, :class:`~.costs.TorqueRegularisation` (about τ_ff),
  each node's weighted by its duration / ``node_dt``, the terminal node by ``terminal_scale``;
* box: ``|u| ≤ limits`` on every node.  :func:`~.solver.check_box` runs before the first
  solve: limits below gravity compensation at the start → :class:`~.errors.InfeasibleBoxError`.

Warm start: the previous solution, read at the new node times (its torque held over its
nodes), rolled out from the measured state.  Budget per control step: ``max_iter``
iterations and, if set, ``time_budget`` seconds (between iterations).

**Non-convergence** is never silent: a step whose solve stops on the budget (or on the
regulariser) before crocoddyl's stopping criterion is met is an :class:`MPCEvent` of kind
``"not_converged"`` (time, iterations, stopping value, why) in :attr:`MPCController.events`,
counted in :meth:`MPCController.summary`.  The torque applied then is the first control of
the solver's last iterate — a descent step from the warm start, within the box; when no
iteration was accepted this is the warm start, i.e. the previous solution shifted to the
new time.  A non-finite solution (``"solver_failure"``) applies the warm start's first
control instead (the previous solution shifted), also counted.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..control.base import Controller, computed_torque
from .action import ReducedStepAction
from .costs import BasePathCost, Cost, JointTrackingCost, NodeReference, TorqueRegularisation, VelocityTrackingCost
from .errors import OCPError, crocoddyl
from .solver import box_solver, check_box, solve_budgeted
from .state import TreeState

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from ..trajectories import ReferenceSample

__all__ = ["MPCSettings", "MPCEvent", "MPCController"]


@dataclass
class MPCSettings:
    """Horizon, node step, weights and budget of :class:`MPCController` (SI units).

    ``horizon``: running nodes (first of the control period, the rest of ``node_dt`` s);
    ``w_base`` (x, y, θ; 1/m², 1/rad²), ``w_joints`` (independent joints, 1/rad²),
    ``w_eta`` (η), ``w_tau`` (1/(N·m)², about τ_ff): cost weights (scalars or per entry);
    ``terminal_scale``: the terminal node's weight; ``max_iter``, ``time_budget`` (s or None),
    ``th_stop``: the per-step budget and crocoddyl's stopping threshold.
    """

    horizon: int = 10
    node_dt: float = 0.04
    w_base: object = 100.0
    w_joints: object = 100.0
    w_eta: object = 1.0
    w_tau: object = 1e-2
    terminal_scale: float = 10.0
    max_iter: int = 3
    time_budget: float | None = None
    th_stop: float = 1e-6

    def as_dict(self) -> dict:
        """The settings as plain JSON-able values."""
        return {
            k: (np.asarray(v).tolist() if isinstance(v, (np.ndarray, list, tuple)) else v)
            for k, v in asdict(self).items()
        }


@dataclass
class MPCEvent:
    """A control step whose solve did not converge (``kind``: ``not_converged`` or
    ``solver_failure``), with what was applied (``applied``: ``last_iterate`` or
    ``previous_shifted``)."""

    t: float
    kind: str
    reason: str
    iterations: int
    stop: float
    applied: str


@dataclass
class _Log:
    t: list = field(default_factory=list)
    solve_time: list = field(default_factory=list)
    iterations: list = field(default_factory=list)
    converged: list = field(default_factory=list)
    cost: list = field(default_factory=list)


class MPCController(Controller):
    """Receding-horizon Box-FDDP controller (see the module docstring).

    Args:
        robot: the robot (its Pinocchio dynamics are the prediction model).
        reference: ``ref(t)`` (vectorised) giving ``q`` = ξ_d (robot.coordinates order),
            ``eta`` = η_d and ``eta_dot`` = η̇_d, as :func:`mmdyn.papers.omni.omni_paper_reference`
            and :class:`mmdyn.papers.diff.DiffReference` do.
        dt: the control period (s): the simulation's step.
        limits: the torque box (N·m, per actuator or one for all).
        settings: :class:`MPCSettings`.
        costs: replace the default running costs (a list of :class:`~.costs.Cost`).
        compiled: the nodes' compiled path (:class:`mmdyn.fast.FastNode`, default) or, False,
            their plain path — the same numbers to 1e-12 per node (see :class:`~.action.ReducedStepAction`).
    """

    def __init__(
        self,
        robot: MobileManipulator,
        reference: Callable[[np.ndarray], ReferenceSample],
        *,
        dt: float,
        limits: ArrayLike,
        settings: MPCSettings | None = None,
        costs: Sequence[Cost] | None = None,
        compiled: bool = True,
    ) -> None:
        super().__init__(robot, limits=limits)
        if self.limits is None:
            raise OCPError("MPCController needs a torque box: limits (N·m) per actuator or one for all")
        self.settings = st = settings if settings is not None else MPCSettings()
        if int(st.horizon) < 1:
            raise OCPError(f"MPC horizon must be ≥ 1 node, got {st.horizon!r}")
        if not (np.isfinite(st.node_dt) and st.node_dt > 0) or not (np.isfinite(dt) and dt > 0):
            raise OCPError(f"MPC dt and node_dt must be positive seconds, got dt={dt!r}, node_dt={st.node_dt!r}")
        if int(st.max_iter) < 1:
            raise OCPError(f"MPC max_iter must be ≥ 1, got {st.max_iter!r}")
        croc = crocoddyl()
        self.reference = reference
        self.dt = float(dt)
        self.state = TreeState(robot)
        if costs is None:
            costs = [
                BasePathCost(robot, st.w_base),
                JointTrackingCost(robot, st.w_joints),
                VelocityTrackingCost(robot, st.w_eta),
                TorqueRegularisation(robot, st.w_tau),
            ]
        self.cost_terms = list(costs)
        n = int(st.horizon)
        self.offsets = np.concatenate([[0.0], self.dt + st.node_dt * np.arange(n)])  # node start times, + terminal
        self.running = [
            ReducedStepAction(
                robot,
                self.dt if k == 0 else st.node_dt,
                self.cost_terms,
                limits=self.limits,
                state=self.state,
                compiled=compiled,
            )
            for k in range(n)
        ]
        for m in self.running:
            m.scale = m.dt / st.node_dt
        self.terminal = ReducedStepAction(
            robot, st.node_dt, self.cost_terms, terminal=True, state=self.state, compiled=compiled
        )
        self.terminal.scale = float(st.terminal_scale)
        self._croc = croc
        self.reset()

    # ------------------------------------------------------------------ bookkeeping
    def reset(self) -> None:
        """Forget the previous solution, the events and the log (a new run)."""
        self.problem = None
        self.solver = None
        self._prev = None  # (node times, us)
        self._tau_ff: dict[float, np.ndarray] = {}
        self.events: list[MPCEvent] = []
        self.log = _Log()
        self.box_checked = False

    def prepare(self, times: np.ndarray) -> None:
        """A new run on the time grid ``times``: resets the controller."""
        self.reset()

    def summary(self) -> dict:
        """Counts and solve times of the run so far (s)."""
        st = np.asarray(self.log.solve_time)
        it = np.asarray(self.log.iterations)
        kinds = [e.kind for e in self.events]
        return {
            "steps": int(st.size),
            "not_converged": kinds.count("not_converged"),
            "solver_failure": kinds.count("solver_failure"),
            "solve_time_median_s": float(np.median(st)) if st.size else None,
            "solve_time_p95_s": float(np.percentile(st, 95)) if st.size else None,
            "solve_time_max_s": float(st.max()) if st.size else None,
            "iterations_mean": float(it.mean()) if it.size else None,
            "iterations_max": int(it.max()) if it.size else None,
            "settings": self.settings.as_dict(),
        }

    # ------------------------------------------------------------------ references
    def _feedforward(self, times: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        out = np.empty((times.size, self.nu))
        robot = self.robot
        for k, t in enumerate(times):
            key = round(float(t), 9)
            tau = self._tau_ff.get(key)
            if tau is None:
                xi = ref.q[k]
                q = robot.configuration(*xi[:3], joints=xi[3:])
                tau = np.clip(computed_torque(robot, q, ref.eta[k], ref.eta_dot[k]), -self.limits, self.limits)
                self._tau_ff[key] = tau
            out[k] = tau
        return out

    def _set_references(self, t: float) -> np.ndarray:
        times = t + self.offsets
        ref = self.reference(times)
        tau = self._feedforward(times[:-1], ref)
        for k, m in enumerate(self.running):
            m.ref = NodeReference(xi=ref.q[k], eta=ref.eta[k], tau=tau[k])
        self.terminal.ref = NodeReference(xi=ref.q[-1], eta=ref.eta[-1])
        return tau

    # ------------------------------------------------------------------ the law
    def command(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """The torque of the first node of the plan solved from ``(q, η)`` at ``t`` (clipped to the box)."""
        st = self.settings
        if not self.box_checked:
            check_box(self.robot, q, self.limits)  # before anything is solved
            self.box_checked = True
        s0 = self.state.state_of(q, eta)
        tau_ff = self._set_references(float(t))
        times = float(t) + self.offsets[:-1]
        if self.problem is None:
            self.problem = self._croc.ShootingProblem(s0, self.running, self.terminal)
            self.solver = box_solver(self.problem, st.th_stop)
            us = [u.copy() for u in tau_ff]
        else:
            self.problem.x0 = s0
            prev_t, prev_u = self._prev
            j = np.clip(np.searchsorted(prev_t, times + 1e-12, side="right") - 1, 0, len(prev_u) - 1)
            us = [prev_u[i].copy() for i in j]
        xs = self.problem.rollout(us)
        stats = solve_budgeted(self.solver, xs, us, max_iter=st.max_iter, time_budget=st.time_budget, is_feasible=True)
        u = np.array(self.solver.us[0])
        sol_us = [np.array(v) for v in self.solver.us]
        if not np.all(np.isfinite(u)) or not all(np.all(np.isfinite(v)) for v in sol_us):
            u = np.clip(us[0], -self.limits, self.limits)
            sol_us = [np.clip(v, -self.limits, self.limits) for v in us]
            self.events.append(
                MPCEvent(
                    float(t), "solver_failure", "non-finite solution", stats.iterations, stats.stop, "previous_shifted"
                )
            )
        elif not stats.converged:
            self.events.append(
                MPCEvent(float(t), "not_converged", stats.reason, stats.iterations, stats.stop, "last_iterate")
            )
        self._prev = (times, sol_us)
        log = self.log
        log.t.append(float(t))
        log.solve_time.append(stats.time_s)
        log.iterations.append(stats.iterations)
        log.converged.append(stats.converged)
        log.cost.append(stats.cost)
        return u
