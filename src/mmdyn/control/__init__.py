"""Controllers that consume a reduced model (``reduced(q, eta)`` → D̄, C̄η + Ḡ, P).

* :mod:`.laws` — each law written once, plain numpy (the readable references of the compiled
  kernels of :mod:`mmdyn.fast.laws`), and the tracking errors of both papers.
* :mod:`.base` — the interface (``controller(t, q, eta) -> tau``, saturation, errors) and
  the computed-torque step τ = P⁻¹(D̄ a + C̄η + Ḡ).
* :mod:`.omni` — the omni paper's law (33), closed loop (34), Table I gains.
* :mod:`.diff` — the diff paper's law (14)-(18), errors (12)-(13), Tables 2-4 gains,
  stability conditions (30)-(31).
* :mod:`.generic` — the papers' laws for any robot of their kind: (33) on any holonomic base
  with any arm (:class:`HolonomicComputedTorque`), (14)-(18) on any differential or skid base
  with per-joint arm gains (:class:`ArmLeaderFollower`), and their reference builders.
* :mod:`.steered` — the (1,1) steered base (tricycle) with any arm: flatness feed-forward,
  a Kanayama kinematic loop, computed torque (:class:`SteeredTracking`, :class:`steered_reference`);
  the (1,2) swerve: a pose loop through the reference wheel (:class:`SwerveTracking`, :class:`swerve_reference`).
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
from .generic import ArmLeaderFollower, HolonomicComputedTorque, holonomic_reference, leader_follower_reference
from .laws import (
    holonomic_acceleration,
    holonomic_errors,
    leader_follower_acceleration,
    world_rates,
)
from .omni import OmniComputedTorque, OmniGains, closed_loop_matrix
from .steered import SteeredTracking, SwerveTracking, steered_reference, swerve_reference

__all__ = [
    "ArmLeaderFollower",
    "Controller",
    "DiffGains",
    "DiffLeaderFollower",
    "HolonomicComputedTorque",
    "Model",
    "OmniComputedTorque",
    "OmniGains",
    "PAPER_DIFF_GAINS",
    "StabilityConditions",
    "SteeredTracking",
    "SwerveTracking",
    "check_gains",
    "closed_loop_matrix",
    "computed_torque",
    "coordinate_indices",
    "holonomic_acceleration",
    "holonomic_errors",
    "holonomic_reference",
    "leader_follower_acceleration",
    "leader_follower_reference",
    "leader_follower_errors",
    "stability_conditions",
    "steered_reference",
    "swerve_reference",
    "world_rates",
]
