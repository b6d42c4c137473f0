"""Inertial parameters and the reduced regressor — the part of identification the robot
object itself offers (``robot.reduced_regressor``), kept apart from :mod:`mmdyn.identification`
(logs, estimates, excitation, the CLI) so that the core does not import the application:

* :mod:`.parameters` — the parameter vector π: names (``m_link1``, ``mx_link2``, …), units,
  Pinocchio's ``toDynamicParameters`` order, the bodies of the tree and their pseudo-inertias;
* :mod:`.regressor` — the reduced regressor ``W(q, η, η̇) π = P τ`` and where it holds.
"""

from __future__ import annotations

from .._lazy import lazy_exports

lazy_exports(__name__, {
    ".parameters": ("ParameterLayout", "body_links", "pseudo_inertia"),
    ".regressor": ("ReducedRegressor", "regressor_for"),
})  # fmt: skip

__all__ = ["ParameterLayout", "ReducedRegressor", "body_links", "pseudo_inertia", "regressor_for"]
