"""Optimal control and MPC on mmdyn's reduced dynamics, with crocoddyl (``pip install "mmdyn[ocp]"``).

* :mod:`.state` — :class:`TreeState`: crocoddyl state on the simulator's state s = [x, η]
  (tree coordinates x, reduced velocities η), angles differenced on the circle.
* :mod:`.costs` — base-path, joint, velocity and end-effector tracking, torque regularisation
  (Gauss-Newton residual costs with exact Jacobians).
* :mod:`.action` — :class:`ReducedStepAction`: a discrete crocoddyl action model whose
  transition is the simulator's own RK4 + zero-order-hold step and whose derivatives are
  :class:`~mmdyn.simulation.derivatives.StepDerivatives` (analytic).
* :mod:`.solver` — torque boxes checked against gravity compensation
  (:func:`check_box`), Box-FDDP under an iteration / time budget (:func:`solve_budgeted`).
* :mod:`.mpc` — :class:`MPCController`: receding-horizon control usable by
  :func:`mmdyn.simulation.simulate` like the controllers of :mod:`mmdyn.control`.

crocoddyl is imported when a model is built, not when this package is imported.
"""

from __future__ import annotations

from .._lazy import lazy_exports

lazy_exports(
    __name__,
    {
        ".errors": ("OCPError", "InfeasibleBoxError", "OCPDependencyError"),
        ".state": ("TreeState",),
        ".costs": (
            "BasePathCost",
            "JointTrackingCost",
            "VelocityTrackingCost",
            "EndEffectorCost",
            "TorqueRegularisation",
            "NodeReference",
        ),
        ".action": ("ReducedStepAction",),
        ".solver": ("check_box", "gravity_torque", "solve_budgeted", "SolveStats"),
        ".mpc": ("MPCController", "MPCSettings", "MPCEvent"),
    },
)

__all__ = [
    "OCPError",
    "InfeasibleBoxError",
    "OCPDependencyError",
    "TreeState",
    "BasePathCost",
    "JointTrackingCost",
    "VelocityTrackingCost",
    "EndEffectorCost",
    "TorqueRegularisation",
    "NodeReference",
    "ReducedStepAction",
    "check_box",
    "gravity_torque",
    "solve_budgeted",
    "SolveStats",
    "MPCController",
    "MPCSettings",
    "MPCEvent",
]
