"""A simulation's record, and writing it atomically (npz + JSON metrics).

Arrays (N + 1 rows for N steps; row k at time ``t[k]``):

* ``t`` (s); ``x`` tree coordinates (world-frame base pose with θ *unwrapped*, joint
  angles); ``q`` Pinocchio configurations; ``eta`` reduced velocities;
* ``tau``: the torque applied over ``[t[k], t[k+1])`` (zero-order hold; for continuous
  runs, the control at ``t[k]``); ``tau_cmd``: what the controller asked for before
  saturation.  The last row is the control at the final state (not applied).

``meta`` says how the run was made (dt, method, plant, noise, runtime ...).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import io

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["SimulationResult"]


@dataclass
class SimulationResult:
    """A run's arrays (see the module docstring), the names of η's entries and of the
    actuators, and ``meta``; :meth:`save` writes it atomically, :meth:`load` reads it back."""

    t: np.ndarray
    x: np.ndarray
    q: np.ndarray
    eta: np.ndarray
    tau: np.ndarray
    tau_cmd: np.ndarray
    eta_names: tuple[str, ...] = ()
    actuator_names: tuple[str, ...] = ()
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def n_steps(self) -> int:
        """The number of steps (one row fewer than ``t``)."""
        return len(self.t) - 1

    def coordinates(self, robot: MobileManipulator) -> np.ndarray:
        """Minimal coordinates [x, y, θ (unwrapped), independent joints] per row."""
        from ..control.base import coordinate_indices

        return self.x[:, coordinate_indices(robot)]

    def save(self, path: str | Path, *, metrics: dict[str, Any] | None = None) -> Path:
        """Write ``path`` (.npz) atomically; with ``metrics``, also ``<stem>.json`` next to it."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        io.write_npz(
            path, t=self.t, x=self.x, q=self.q, eta=self.eta, tau=self.tau, tau_cmd=self.tau_cmd,
            eta_names=np.array(self.eta_names), actuator_names=np.array(self.actuator_names),
            meta=np.array(json.dumps(io.to_jsonable(self.meta))),
        )  # fmt: skip
        if metrics is not None:
            io.write_json(path.with_suffix(".json"), {"meta": self.meta, "metrics": metrics})
        return path

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """The result :meth:`save` wrote to ``path`` (.npz)."""
        with np.load(path, allow_pickle=False) as z:
            return cls(
                t=z["t"], x=z["x"], q=z["q"], eta=z["eta"], tau=z["tau"], tau_cmd=z["tau_cmd"],
                eta_names=tuple(str(s) for s in z["eta_names"]),
                actuator_names=tuple(str(s) for s in z["actuator_names"]),
                meta=json.loads(str(z["meta"])),
            )  # fmt: skip
