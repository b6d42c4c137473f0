r"""Does the identified model track better?  The omni paper's computed torque on the plant.

:func:`tracking_comparison` runs the holonomic computed-torque law (the omni paper's (33),
:class:`~mmdyn.control.HolonomicComputedTorque`, kp = 25, kd = 10 — ``mmdyn track``'s
defaults) on a **plant** with the parameters ``plant_pi``, its model being in turn:

* the plant itself (exact: the floor the law reaches),
* the URDF's (the robot as loaded),
* the identified (``identified_pi``),

along ``mmdyn track``'s circle with harmonic arm references, starting 5 cm / 0.05 rad off
the reference.  Each model is a robot loaded from a URDF written by :mod:`.writeback` (so
the compiled path runs); the band is ``max |ξ − ξ_d|`` per coordinate over the second half
of the run (after convergence).  Holonomic bases only (the diff paper's leader-follower law
takes no separate model).
"""

from __future__ import annotations

import tempfile
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import IdentificationError
from ..inertial.regressor import regressor_for
from .writeback import write_urdf

__all__ = ["tracking_comparison"]


def _robot_with(robot: Any, pi: np.ndarray, folder: Path, name: str) -> Any:
    from ..description.notices import MmdynWarning
    from ..robot import load

    path = write_urdf(folder / f"{name}.urdf", robot, regressor_for(robot).layout, pi)
    with warnings.catch_warnings():  # a plant scaled from a URDF with non-physical links stays non-physical
        warnings.simplefilter("ignore", MmdynWarning)
        return load(path, joint_damping=False, joint_friction=False)


def tracking_comparison(
    robot: Any, plant_pi: np.ndarray, identified_pi: np.ndarray, *, t_final: float = 20.0, dt: float = 0.002
) -> dict[str, np.ndarray]:
    """The band after convergence per coordinate (ξ = [x, y, θ, joints]) with each model
    (``"exact"``, ``"urdf"``, ``"identified"``), see the module docstring."""
    from ..apps.track.track import arm_references
    from ..control import HolonomicComputedTorque, holonomic_reference
    from ..simulation import simulate
    from ..trajectories import Harmonic
    from ..trajectories.planar import circle

    if robot.base_type.law != "holonomic":
        raise IdentificationError(
            f"tracking_comparison: {robot.name}'s {robot.base_kind} base; the computed-torque comparison needs a "
            f"holonomic base (omni, mecanum, swedish, planar)"
        )
    frame = getattr(robot.base_map, "frame", "world")
    ref = holonomic_reference(circle(), arm_references(robot), theta=Harmonic.sin(0.2, 0.3), eta_frame=frame)
    s0 = ref(0.0)
    q0 = robot.configuration(s0.q[0] + 0.05, s0.q[1] - 0.05, s0.q[2] + 0.05, s0.q[3:])
    out: dict[str, np.ndarray] = {}
    with tempfile.TemporaryDirectory(prefix="mmdyn-track-") as tmp:
        folder = Path(tmp)
        plant = _robot_with(robot, plant_pi, folder, "plant")
        models = {"exact": plant, "urdf": robot, "identified": _robot_with(robot, identified_pi, folder, "identified")}
        for key, model in models.items():
            law = HolonomicComputedTorque(robot, ref, kp=25.0, kd=10.0, model=model)
            res = simulate(robot, law, t_final=t_final, dt=dt, q0=q0, eta0=s0.eta, plant=plant)
            xi = np.array([robot.coordinates(q, check=False) for q in res.q])
            e = xi - ref(res.t).q
            e[:, 2] = np.angle(np.exp(1j * e[:, 2]))
            out[key] = np.abs(e[res.t >= 0.5 * t_final]).max(axis=0)
    return out
