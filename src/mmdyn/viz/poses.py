"""The papers' start poses, used by ``mmdyn view`` and as the default pose of a scene.

* omni (Villarreal-Cervantes et al.): χ(0) = base at the origin facing +x,
  q1 = π/2, q2 = π, q3 = 0.
* diff (Pérez-Fuentevilla et al.), the circle case: base at (3.5, 3.0) heading π/2, arm at
  the inverse kinematics of z_ef = 0.35 m, ψ_ef = 0:
  φ1 = asin((z_ef − R − h/2 − L2·sin ψ_ef) / L1), φ2 = ψ_ef − φ1.
* any other robot: :meth:`~mmdyn.MobileManipulator.neutral`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..exceptions import MmdynError

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["start_configuration", "DIFF_START_EE_HEIGHT"]

#: z_ef of the diff paper's start pose (m); ψ_ef = 0.
DIFF_START_EE_HEIGHT = 0.35


def _param_robot(robot: MobileManipulator) -> str | None:
    params = getattr(robot.description, "params", None) or {}
    return params.get("robot")


def _omni_start(robot: MobileManipulator) -> np.ndarray:
    """The omni paper's start pose (arm at q = (π/2, π, 0))."""
    return robot.configuration(0.0, 0.0, 0.0, joints=[np.pi / 2, np.pi, 0.0])


def _diff_start(robot: MobileManipulator) -> np.ndarray:
    """The diff paper's start pose (end effector at its start height)."""
    p = robot.description.params
    R = float(p["wheels"]["radius"])
    h = float(p["chassis"]["height"])
    L1 = float(p["arm"]["link1"]["length"])
    L2 = float(p["arm"]["link2"]["length"])
    psi = 0.0
    s = (DIFF_START_EE_HEIGHT - R - h / 2 - L2 * np.sin(psi)) / L1
    if not -1.0 <= s <= 1.0:
        raise MmdynError(
            f"diff start pose: z_ef = {DIFF_START_EE_HEIGHT} m is out of reach with these "
            f"parameters (R = {R}, h = {h}, L1 = {L1}, L2 = {L2}: sin φ1 = {s:.4g})"
        )
    phi1 = float(np.arcsin(s))
    return robot.configuration(3.5, 3.0, np.pi / 2, joints=[phi1, psi - phi1])


#: built-in robot name → its papers' start configuration
_STARTS = {"omni": _omni_start, "diff": _diff_start}


def start_configuration(robot: MobileManipulator) -> np.ndarray:
    """The start configuration (Pinocchio ``q``) of the papers' robots, else neutral."""
    start = _STARTS.get(_param_robot(robot))
    return robot.neutral() if start is None else start(robot)
