r"""The omni paper's simulation scenario: robot, reference, gains, step, duration, start state.

**omni** (Villarreal-Cervantes et al., Sec. IV): classical RK4, step 5 ms, t_f = 150 s,
χ(0) = [0, 0, 0, π/2, π, 0, 0, …, 0] (base at the origin at rest, q1 = π/2, q2 = π,
q3 = 0), reference (39)-(44), k_p = 1.5791 and k_d = 2.5133 for every coordinate
(Table I).  The reference starts at ξ_d(0) = [0, -1.5 m, 0, 0, 0, 0] moving at
ẋ_d(0) = 1.414 m/s, so the run starts 1.5 m, π/2 and π rad off and converges.
The error band is measured after ``t_conv`` = 20 s (the critically damped closed loop
(34) has ω_n = 1.2566 rad/s: (1 + ω_n t) e^{-ω_n t} < 2e-10 at 20 s, so what is left is
the steady band, not the transient).

``quick=True`` shortens the run (6 s, band after 4 s) for CI; the numbers are then not the
paper's.  ``gains``, ``t_final``, ``t_conv`` and ``dt`` replace the paper's (a sweep point, a
robustness run): a scenario is built with them, never changed afterwards.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ...cases.scenarios import Scenario
from ...control import holonomic_errors
from .control import OmniComputedTorque, OmniGains
from .reference import omni_paper_reference

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ...robot import MobileManipulator
    from ...simulation import SimulationResult

__all__ = ["OmniScenario"]


class OmniScenario(Scenario):
    """The omni paper's run (see the module docstring)."""

    def __init__(
        self,
        robot: MobileManipulator | None = None,
        *,
        quick: bool = False,
        gains: OmniGains | None = None,
        t_final: float | None = None,
        t_conv: float | None = None,
        dt: float | None = None,
    ) -> None:
        import mmdyn

        robot = mmdyn.load("omni") if robot is None else robot
        frame = getattr(robot.base_map, "frame", "world")
        super().__init__(
            name="omni", robot=robot, reference=omni_paper_reference(eta_frame=frame),
            dt=0.005 if dt is None else float(dt),
            t_final=(6.0 if quick else 150.0) if t_final is None else float(t_final),
            t_conv=(4.0 if quick else 20.0) if t_conv is None else float(t_conv),
            q0=robot.configuration(0.0, 0.0, 0.0, joints=[np.pi / 2, np.pi, 0.0]), eta0=np.zeros(robot.n_eta),
            quick=quick,
        )  # fmt: skip
        self.gains = OmniGains.paper() if gains is None else gains
        self.settings = {
            "integrator": "classical RK4, control held over each step (zero-order hold)", "dt_s": self.dt,
            "t_final_s": self.t_final, "band_after_s": self.t_conv,
            "chi0": "[0, 0, 0, pi/2, pi, 0, 0, 0, 0, 0, 0, 0]", "kp": self.gains.kp.tolist(),
            "kd": self.gains.kd.tolist(), "reference": "(39)-(44)",
        }  # fmt: skip

    def controller(self, *, model: Any = None, limits: ArrayLike | None = None) -> OmniComputedTorque:
        """The computed-torque law (33) of this run; ``model``: the controller's own dynamics model
        (default: the robot's), ``limits``: |τ| saturation per actuator (N·m; default none)."""
        return OmniComputedTorque(self.robot, self.reference, gains=self.gains, model=model, limits=limits)

    def errors(self, result: SimulationResult) -> dict[str, np.ndarray]:
        """e = ξ_d - ξ (θ wrapped), ė = ξ̇_d - ξ̇, z = [e, ė] (34) along a run."""
        robot = self.robot
        ref = self.reference(result.t)
        err = holonomic_errors(
            result.coordinates(robot),
            result.eta,
            ref.q,
            ref.qdot,
            body=getattr(robot.base_map, "frame", "world") == "body",
        )
        e, edot = err["e"], err["edot"]
        return {"e": e, "edot": edot, "z": np.hstack([e, edot])}

    def desired_paths(self, n: int = 1500) -> dict[str, np.ndarray]:
        """World points of the desired base path and end-effector path (FK at ξ_d(t))."""
        t = self.times(n)
        q = self.reference(t).q
        base = np.column_stack([q[:, 0], q[:, 1], np.zeros(len(t))])
        ee = np.array([self.robot.frame_placement(self.robot.configuration(*c[:3], joints=c[3:]), "end_effector")
                       .translation for c in q])  # fmt: skip
        return {"base_desired": base, "ee_desired": ee}
