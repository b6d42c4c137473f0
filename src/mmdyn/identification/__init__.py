"""Identification of a wheeled mobile manipulator's parameters from joint encoders and torques.

Modules, one concept each:

* :mod:`.parameters` — the parameter vector π: names (``m_link1``, ``mx_link2``, …), units,
  nominal values, the pseudo-inertia;
* :mod:`.regressor` — the reduced regressor ``W(q, η, η̇) π = P τ``
  (``robot.reduced_regressor``), where it holds and where it does not (skid steering);
* :mod:`.base` — the base parameters: the identifiable combinations, by QR with column
  pivoting on a rich random sample, with their names.

The workflow and a worked example: ``docs/identification.md``.
"""

from .base import BaseParameters, base_parameters
from .parameters import ParameterLayout, body_links, pseudo_inertia
from .regressor import ReducedRegressor, regressor_for

__all__ = [
    "BaseParameters",
    "ParameterLayout",
    "ReducedRegressor",
    "base_parameters",
    "body_links",
    "pseudo_inertia",
    "regressor_for",
]
