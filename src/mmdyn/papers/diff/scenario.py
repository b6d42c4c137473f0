r"""The diff paper's simulation scenarios: robot, reference, gains, step, duration, start state.

**diff** (Pérez-Fuentevilla et al., Sec. 4): the paper gives no step, duration or initial
state.  mmdyn uses RK4 with a step of 1 ms (a 1 kHz digital controller; the fastest
closed-loop pole, ≈ -70 1/s, gives dt·|λ| = 0.07), t_f = 20 s (about three laps of each
2π-periodic path) and starts the robot **at rest, offset from the reference** by
Δξ = [-0.3 m, +0.2 m, +0.3 rad, -0.2 rad, +0.2 rad] (x, y, θ, φ1, φ2), so convergence
shows.  Error bands are measured after ``t_conv`` = 10 s.  Gains: Tables 2, 3, 4.

``quick=True`` shortens every run (1 s, band after 0.75 s) for CI; the numbers are then not
the paper's.  ``gains``, ``t_final``, ``t_conv`` and ``dt`` replace the paper's: a scenario is
built with them, never changed afterwards.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ...cases.scenarios import Scenario
from ...control import leader_follower_errors
from .control import DiffGains, DiffLeaderFollower
from .reference import ArmGeometry, diff_paper_reference

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ...robot import MobileManipulator
    from ...simulation import SimulationResult

__all__ = ["DiffScenario", "DIFF_OFFSET"]

#: The diff runs' initial offset from the reference, Δξ = [x, y, θ, φ1, φ2] (m, m, rad, rad, rad).
DIFF_OFFSET = (-0.3, 0.2, 0.3, -0.2, 0.2)


class DiffScenario(Scenario):
    """One of the diff paper's runs: ``trajectory`` in circle, lemniscate, lissajous."""

    def __init__(
        self,
        trajectory: str,
        robot: MobileManipulator | None = None,
        *,
        quick: bool = False,
        gains: DiffGains | None = None,
        t_final: float | None = None,
        t_conv: float | None = None,
        dt: float | None = None,
    ) -> None:
        import mmdyn

        robot = mmdyn.load("diff") if robot is None else robot
        arm = ArmGeometry.from_robot(robot)
        ref = diff_paper_reference(trajectory, arm)
        start = ref(0.0).q + np.array(DIFF_OFFSET)
        super().__init__(
            name=f"diff-{trajectory}", robot=robot, reference=ref, dt=0.001 if dt is None else float(dt),
            t_final=(1.0 if quick else 20.0) if t_final is None else float(t_final),
            t_conv=(0.75 if quick else 10.0) if t_conv is None else float(t_conv),
            q0=robot.configuration(*start[:3], joints=start[3:]),
            eta0=np.zeros(robot.n_eta), quick=quick,
        )  # fmt: skip
        self.trajectory = trajectory
        self.arm = arm
        self.gains = DiffGains.paper(trajectory) if gains is None else gains
        self.settings = {
            "integrator": "classical RK4, control held over each step (zero-order hold)", "dt_s": self.dt,
            "t_final_s": self.t_final, "band_after_s": self.t_conv,
            "initial_offset": dict(zip(["x_m", "y_m", "theta_rad", "phi1_rad", "phi2_rad"], DIFF_OFFSET)),
            "initial_eta": "0 (at rest)", "kp": self.gains.kp.tolist(), "k": self.gains.k.tolist(),
        }  # fmt: skip

    def controller(self, *, model: Any = None, limits: ArrayLike | None = None) -> DiffLeaderFollower:
        """The leader-follower law (14)-(18) of this run; ``model``: the controller's own dynamics
        model (default: the robot's), ``limits``: |τ| saturation per actuator (N·m; default none)."""
        return DiffLeaderFollower(self.robot, self.reference, self.gains, model=model, limits=limits)

    def errors(self, result: SimulationResult) -> dict[str, np.ndarray]:
        """(12), (13), e_η, e_φ, e_Γ (20) along a run (see :func:`leader_follower_errors`)."""
        return leader_follower_errors(result.coordinates(self.robot), result.eta, self.reference(result.t))

    def desired_paths(self, n: int = 1500) -> dict[str, np.ndarray]:
        """World points of the desired base path and end-effector path (the arm's FK at ξ_d(t))."""
        t = self.times(n)
        q = self.reference(t).q
        return {
            "base_desired": np.column_stack([q[:, 0], q[:, 1], np.zeros(len(t))]),
            "ee_desired": self.arm.end_effector(q),
        }
