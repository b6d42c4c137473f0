"""Controllers that consume a reduced model (``reduced(q, eta)`` → D̄, C̄η + Ḡ, P).

* :mod:`.laws` — each law written once, plain numpy (the readable references of the compiled
  kernels of :mod:`mmdyn.fast.laws`), and the tracking errors of both papers.
* :mod:`.base` — the interface (``controller(t, q, eta) -> tau``, saturation, errors) and
  the computed-torque step τ = P⁻¹(D̄ a + C̄η + Ḡ).
* :mod:`.generic` — the papers' laws for any robot of their kind: (33) on any holonomic base
  with any arm (:class:`HolonomicComputedTorque`), (14)-(18) on any differential or skid base
  with per-joint arm gains (:class:`ArmLeaderFollower`), and their reference builders.
* :mod:`.steered` — the (1,1) steered base (tricycle) with any arm: flatness feed-forward,
  a Kanayama kinematic loop, computed torque (:class:`SteeredTracking`, :class:`steered_reference`);
  the (1,2) swerve: a pose loop through the reference wheel (:class:`SwerveTracking`, :class:`swerve_reference`).

The papers' own controllers, for the papers' robots with the papers' gain tables, live in
their packages: :mod:`mmdyn.papers.omni.control` (law (33), Table I) and
:mod:`mmdyn.papers.diff.control` (law (14)-(18), Tables 2-4, conditions (30)-(31)).
"""

from .base import Controller, Model, check_gains, computed_torque, coordinate_indices
from .generic import ArmLeaderFollower, HolonomicComputedTorque, holonomic_reference, leader_follower_reference
from .laws import (
    holonomic_acceleration,
    holonomic_errors,
    leader_follower_acceleration,
    leader_follower_errors,
    world_rates,
)
from .steered import SteeredTracking, SwerveTracking, steered_reference, swerve_reference

__all__ = [
    "ArmLeaderFollower",
    "Controller",
    "HolonomicComputedTorque",
    "Model",
    "SteeredTracking",
    "SwerveTracking",
    "check_gains",
    "computed_torque",
    "coordinate_indices",
    "holonomic_acceleration",
    "holonomic_errors",
    "holonomic_reference",
    "leader_follower_acceleration",
    "leader_follower_reference",
    "leader_follower_errors",
    "steered_reference",
    "swerve_reference",
    "world_rates",
]
