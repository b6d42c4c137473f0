r"""Torque boxes and Box-FDDP under a per-step budget.

:func:`check_box` — before anything is solved: the torque that holds the robot still at a
configuration, ``τ_g`` with ``P τ_g = Ḡ(q)`` (:func:`gravity_torque`: computed torque with
η = 0, a = 0), must lie inside the box ``|τ| ≤ limits``; if it does not, no torque inside
the box can even keep the arm where it is and every trajectory the solver returns would be
the box's corner, so :class:`~.errors.InfeasibleBoxError` names the actuators, the torque
needed and the limit.

:func:`solve_budgeted` — crocoddyl's ``SolverBoxFDDP`` (box-constrained feasibility-driven
DDP) from a warm start, stopped at ``max_iter`` iterations or once ``time_budget`` seconds
have passed (checked between iterations, so one iteration may overrun it), whichever comes
first; returns :class:`SolveStats` saying whether it converged (crocoddyl's stopping
criterion below ``th_stop`` on a feasible trajectory) and why it stopped.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..control.base import computed_torque
from .errors import InfeasibleBoxError, crocoddyl

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["gravity_torque", "check_box", "SolveStats", "solve_budgeted", "box_solver"]


def gravity_torque(robot: MobileManipulator, q: np.ndarray) -> np.ndarray:
    """τ_g with P τ_g = Ḡ(q): the actuator torques that hold the robot at rest at ``q`` (N·m)."""
    n = robot.n_eta
    return np.asarray(computed_torque(robot, np.asarray(q, dtype=float), np.zeros(n), np.zeros(n)), dtype=float)


def check_box(robot: MobileManipulator, q: np.ndarray, limits: ArrayLike) -> np.ndarray:
    """Raise :class:`InfeasibleBoxError` if ``|τ_g(q)| > limits`` for some actuator; else
    return τ_g.  ``limits``: N·m, one per actuator or one for all."""
    lim = np.atleast_1d(np.asarray(limits, dtype=float))
    if lim.size == 1:
        lim = np.full(robot.nu, float(lim[0]))
    tau_g = gravity_torque(robot, q)
    bad = np.flatnonzero(np.abs(tau_g) > lim)
    if bad.size:
        parts = ", ".join(
            f"{robot.actuator_names[i]} needs |τ| = {abs(tau_g[i]):.4g} N·m > limit {lim[i]:.4g}" for i in bad
        )
        raise InfeasibleBoxError(
            f"infeasible torque box: gravity compensation at the start configuration is outside the limits "
            f"({parts}); no torque within the box can hold the robot still, so nothing was solved — raise "
            f"those limits to at least the torque needed, or start from a configuration that needs less",
            needed=tau_g,
            limits=lim,
        )
    return tau_g


@dataclass
class SolveStats:
    """One solve: ``converged``, ``iterations`` (search directions computed: a solve that
    converges after one accepted step counts 2), wall time ``time_s``, crocoddyl's stopping
    value ``stop``, final ``cost``, and ``reason`` (converged / max_iter / time_budget /
    regularisation)."""

    converged: bool
    iterations: int
    time_s: float
    stop: float
    cost: float
    reason: str


def box_solver(problem: Any, th_stop: float = 1e-6) -> Any:
    """A ``SolverBoxFDDP`` on ``problem`` with stopping threshold ``th_stop``."""
    croc = crocoddyl()
    solver = croc.SolverBoxFDDP(problem)
    solver.th_stop = float(th_stop)
    return solver


def solve_budgeted(
    solver: Any,
    xs: Sequence[np.ndarray],
    us: Sequence[np.ndarray],
    *,
    max_iter: int = 10,
    time_budget: float | None = None,
    is_feasible: bool = False,
) -> SolveStats:
    """Run ``solver`` from ``(xs, us)`` within ``max_iter`` iterations and ``time_budget`` s."""
    t0 = time.perf_counter()
    if time_budget is None:
        converged = bool(solver.solve(list(xs), list(us), int(max_iter), is_feasible))
        iters = int(solver.iter) + (1 if converged else 0)
        reason = "converged" if converged else "max_iter"
    else:
        iters, converged, reason = 0, False, "max_iter"
        xs, us = list(xs), list(us)
        while iters < max_iter:
            converged = bool(solver.solve(xs, us, 1, is_feasible))
            iters += 1
            if converged:
                reason = "converged"
                break
            xs, us, is_feasible = list(solver.xs), list(solver.us), bool(solver.isFeasible)
            if time.perf_counter() - t0 >= time_budget:
                reason = "time_budget"
                break
    if not converged and reason == "max_iter" and solver.preg >= solver.reg_max:
        reason = "regularisation"
    return SolveStats(converged, iters, time.perf_counter() - t0, float(solver.stop), float(solver.cost), reason)
