"""Controllers that consume a reduced model (``reduced(q, eta)`` → D̄, C̄η + Ḡ, P).

* :mod:`.base` — the interface (``controller(t, q, eta) -> tau``, saturation, errors) and
  the computed-torque step τ = P⁻¹(D̄ a + C̄η + Ḡ).
* :mod:`.omni` — the omni paper's law (33), closed loop (34), Table I gains.
* :mod:`.diff` — the diff paper's law (14)-(18), errors (12)-(13), Tables 2-4 gains,
  stability conditions (30)-(31).
"""

from .base import Controller, Model, check_gains, computed_torque, coordinate_indices
from .diff import (
    PAPER_DIFF_GAINS,
    DiffGains,
    DiffLeaderFollower,
    StabilityConditions,
    leader_follower_errors,
    stability_conditions,
)
from .omni import OmniComputedTorque, OmniGains, closed_loop_matrix

__all__ = [
    "Controller",
    "DiffGains",
    "DiffLeaderFollower",
    "Model",
    "OmniComputedTorque",
    "OmniGains",
    "PAPER_DIFF_GAINS",
    "StabilityConditions",
    "check_gains",
    "closed_loop_matrix",
    "computed_torque",
    "coordinate_indices",
    "leader_follower_errors",
    "stability_conditions",
]
