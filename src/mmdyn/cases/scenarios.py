r"""A case's simulation scenario: robot, reference, gains, step, duration, start state.

:class:`Scenario` holds the fields every case's run has; each paper's package subclasses
it (:class:`mmdyn.papers.omni.scenario.OmniScenario`,
:class:`mmdyn.papers.diff.scenario.DiffScenario`) with its controller, its errors and its
desired paths.  A scenario is built with its gains and horizon, never changed afterwards.
:func:`mmdyn.cases.scenario` (:mod:`.registry`) is the scenario of a registered case, by name.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..exceptions import UnsupportedOperationError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..control import Controller
    from ..simulation import SimulationResult

__all__ = ["Scenario"]


@dataclass
class Scenario:
    """Common fields: see the subclasses."""

    name: str
    robot: object
    reference: object
    dt: float
    t_final: float
    t_conv: float
    q0: np.ndarray
    eta0: np.ndarray
    quick: bool = False
    settings: dict = field(default_factory=dict)

    def times(self, n: int = 2000) -> np.ndarray:
        """``n`` evenly spaced times from 0 to ``t_final`` (s), for the desired paths and figures."""
        return np.linspace(0.0, self.t_final, n)

    def controller(self, *, model: Any = None, limits: ArrayLike | None = None) -> Controller:
        """The run's controller; ``model``: the controller's own dynamics model (default: the
        robot's), ``limits``: |τ| saturation per actuator (N·m; default none).  A subclass defines it."""
        raise UnsupportedOperationError(f"scenario {self.name!r} ({type(self).__name__}) defines no controller()")

    def errors(self, result: SimulationResult) -> dict[str, np.ndarray]:
        """The tracking errors along a run (the subclass's names).  A subclass defines it."""
        raise UnsupportedOperationError(f"scenario {self.name!r} ({type(self).__name__}) defines no errors()")

    def desired_paths(self, n: int = 1500) -> dict[str, np.ndarray]:
        """World points of the desired base and end-effector paths.  A subclass defines it."""
        raise UnsupportedOperationError(f"scenario {self.name!r} ({type(self).__name__}) defines no desired_paths()")
