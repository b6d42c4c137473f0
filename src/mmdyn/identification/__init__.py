"""Identification of a wheeled mobile manipulator's parameters from joint encoders and torques.

Modules, one concept each:

* :mod:`mmdyn.inertial.parameters` — the parameter vector π: names (``m_link1``, ``mx_link2``, …), units,
  nominal values, the pseudo-inertia;
* :mod:`mmdyn.inertial.regressor` — the reduced regressor ``W(q, η, η̇) π = P τ``
  (``robot.reduced_regressor``), where it holds and where it does not (skid steering);
* :mod:`.base` — the base parameters: the identifiable combinations, by QR with column
  pivoting on a rich random sample, with their names;
* :mod:`.log` — the log layout (npz, CSV) and its reader; :mod:`.samples` — filtering,
  differentiation, η from S;
* :mod:`.estimate` — weighted least squares with the covariance; :mod:`.consistent` — the
  physically consistent estimate (an SDP);
* :mod:`.excitation` — excitation trajectories and simulated plant logs;
* :mod:`.writeback` — the identified URDF; :mod:`.identify` — end to end;
  :mod:`.cli` — ``mmdyn excite`` and ``mmdyn identify``.

Names are imported on first use (``mmdyn --help`` stays light).  The workflow and a worked
example: ``docs/identification.md``.
"""

from __future__ import annotations

from .._lazy import lazy_exports

lazy_exports(
    __name__,
    {
        ".base": ("BaseParameters", "base_parameters"),
        # re-exported for convenience; documented (and in __all__) at home, mmdyn.inertial
        "..inertial.parameters": ("ParameterLayout", "body_links", "pseudo_inertia"),
        "..inertial.regressor": ("ReducedRegressor", "regressor_for"),
        ".log": ("MotionLog", "read_log", "write_log"),
        ".samples": ("Filter", "Samples", "samples_from_log"),
        ".estimate": ("Fit", "fit", "torque_error"),
        ".consistent": ("ConsistentEstimate", "consistent_estimate", "realisable"),
        ".excitation": ("Excitation", "excitation", "perturbed_parameters", "simulate_log"),
        ".writeback": ("identified_urdf", "write_urdf"),
        ".identify": ("Identification", "identify"),
    },
)

__all__ = [
    "BaseParameters",
    "ConsistentEstimate",
    "Excitation",
    "Filter",
    "Fit",
    "Identification",
    "MotionLog",
    "Samples",
    "base_parameters",
    "consistent_estimate",
    "excitation",
    "fit",
    "identified_urdf",
    "identify",
    "perturbed_parameters",
    "read_log",
    "realisable",
    "samples_from_log",
    "simulate_log",
    "torque_error",
    "write_log",
    "write_urdf",
]
