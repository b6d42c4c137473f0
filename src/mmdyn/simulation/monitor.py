"""Divergence detection: a run that blows up stops with a clear error saying when and what.

Checked after every step (:meth:`DivergenceMonitor.check`):

* every state entry finite (no NaN/inf);
* the reduced velocities bounded (``|η_i| ≤ max_speed``, default 1e3 m/s or rad/s:
  beyond that, the run has left any physical regime);
* loop closure: the passive joints of a closed chain (``robot.coupling``) stay on
  ``θ_dep = G θ_ind + c`` within ``drift_tol`` (rad); and, every ``closure_every`` steps,
  the frames the description says coincide (``<mmdyn:closure>``) stay within
  ``closure_tol`` (m).  Integration keeps these exactly in exact arithmetic; drift means
  a wrong rate or a blow-up.

The wheels' rolling and no-side-slip constraints hold by construction (v = S(q) η).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..exceptions import SimulationDivergedError
from ..fast import problem as compiled_checks

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from .coordinates import TreeCoordinates

__all__ = ["DivergenceMonitor"]


class DivergenceMonitor:
    """The divergence checks of one run of ``robot`` in tree coordinates ``coords`` (see the
    module docstring): :meth:`check` raises :class:`~mmdyn.exceptions.SimulationDivergedError`
    (time, step, what) on a non-finite state, ``|η_i| > max_speed``, a loop-closure drift over
    ``drift_tol`` (rad) or, every ``closure_every`` steps, a frame closure gap over
    ``closure_tol`` (m)."""

    def __init__(
        self,
        robot: MobileManipulator,
        coords: TreeCoordinates,
        *,
        drift_tol: float = 1e-6,
        closure_tol: float = 1e-6,
        max_speed: float = 1e3,
        closure_every: int = 50,
    ) -> None:
        self.robot = robot
        self.coords = coords
        self.nx = coords.nx
        self.drift_tol = float(drift_tol)
        self.closure_tol = float(closure_tol)
        self.max_speed = float(max_speed)
        self.closure_every = max(1, int(closure_every))
        model = robot.model
        cp = robot.coupling
        self._dep: np.ndarray | None
        if cp is not None:
            self._dep = np.array([model.idx_vs[model.getJointId(n)] for n in cp.dependent])
            self._ind = np.array([model.idx_vs[model.getJointId(n)] for n in cp.joints])
            self._G, self._c = cp.G, cp.offsets
        else:
            self._dep = None
        dep, ind = (self._dep, self._ind) if self._dep is not None else (np.zeros(0), np.zeros(0))
        G, c = (np.ravel(self._G), np.ravel(self._c)) if self._dep is not None else (np.zeros(0), np.zeros(0))
        #: the checks, packed for :func:`mmdyn.fast.checks.problem` (and the simulation step's last kernel)
        self.packed = np.concatenate([[self.max_speed, self.drift_tol, len(dep), len(ind)], dep, ind, c, G]).astype(
            float
        )
        self._closures: list[tuple[str, str, int, int]] = []
        for c in getattr(robot.description, "closures", ()):
            if model.existFrame(c.frame_a) and model.existFrame(c.frame_b):
                self._closures.append((c.frame_a, c.frame_b, model.getFrameId(c.frame_a), model.getFrameId(c.frame_b)))
        self._data = model.createData()

    @property
    def has_closures(self) -> bool:
        """Whether there are frame closures to check (every ``closure_every`` steps, in Python)."""
        return bool(self._closures)

    def coupling_drift(self, x: np.ndarray) -> float:
        """``max |θ_dep - (G θ_ind + c)|`` (rad); 0 without closed chains."""
        if self._dep is None:
            return 0.0
        return float(np.max(np.abs(x[self._dep] - self._G @ x[self._ind] - self._c)))

    def closure_gap(self, q: np.ndarray) -> tuple[float, str]:
        """Largest distance (m) between frames that should coincide, and which pair."""
        if not self._closures:
            return 0.0, ""
        pin.framesForwardKinematics(self.robot.model, self._data, q)
        worst, which = 0.0, ""
        for a, b, ia, ib in self._closures:
            d = float(np.linalg.norm(self._data.oMf[ia].translation - self._data.oMf[ib].translation))
            if d > worst:
                worst, which = d, f"{a}–{b}"
        return worst, which

    def check(self, t: float, step: int, s: np.ndarray) -> None:
        """Raise :class:`SimulationDivergedError` if state ``s`` at time ``t`` has diverged."""
        if compiled_checks(s, self.nx, self.packed) == 0:
            if self._closures and step % self.closure_every == 0:
                self._check_closure(t, step, s)
            return
        self._diagnose(t, step, s)

    def check_after(self, t: float, step: int, s: np.ndarray, problem: int | None = None) -> None:
        """:meth:`check`, or — when the step already ran the compiled checks and reports their
        ``problem`` code (:meth:`mmdyn.fast.FastZOHStep.watch`) — only the rest."""
        if problem is None:
            self.check(t, step, s)
            return
        if problem:
            self._diagnose(t, step, s)  # raises, saying when and what
        self._check_closure(t, step, s)

    def _diagnose(self, t: float, step: int, s: np.ndarray) -> None:
        """The detailed checks (run when the compiled check found something)."""
        if not np.all(np.isfinite(s)):
            bad = np.flatnonzero(~np.isfinite(s))
            names = self._state_names(bad)
            raise SimulationDivergedError(
                f"simulation diverged at t = {t:.6g} s (step {step}): non-finite state entries {names} "
                f"({s[bad].tolist()}); the step may be too large for the gains, or the torques unbounded",
                t=t,
                step=step,
                what="non-finite state",
            )
        eta = s[self.nx :]
        k = int(np.argmax(np.abs(eta)))
        if abs(eta[k]) > self.max_speed:
            name = self.robot.eta_names[k]
            raise SimulationDivergedError(
                f"simulation diverged at t = {t:.6g} s (step {step}): reduced velocity {name} = {eta[k]:.4g} "
                f"{self.robot.eta_units[k]} exceeds the bound {self.max_speed:g} by {abs(eta[k]) - self.max_speed:.4g}",
                t=t,
                step=step,
                what=f"|{name}| too large",
                value=float(abs(eta[k])),
                tolerance=self.max_speed,
            )
        drift = self.coupling_drift(s[: self.nx])
        if drift > self.drift_tol:
            cp = self.robot.coupling  # a drift needs a closed chain
            raise SimulationDivergedError(
                f"simulation diverged at t = {t:.6g} s (step {step}): loop-closure drift of the passive joints "
                f"{list(cp.dependent) if cp is not None else []} is {drift:.3g} rad, above the tolerance "
                f"{self.drift_tol:.3g} rad (by {drift - self.drift_tol:.3g} rad)",
                t=t,
                step=step,
                what="loop-closure drift",
                value=drift,
                tolerance=self.drift_tol,
            )
        self._check_closure(t, step, s)

    def _check_closure(self, t: float, step: int, s: np.ndarray) -> None:
        if self._closures and step % self.closure_every == 0:
            gap, which = self.closure_gap(self.coords.to_q(s[: self.nx]))
            if gap > self.closure_tol:
                raise SimulationDivergedError(
                    f"simulation diverged at t = {t:.6g} s (step {step}): the closed chain opened, frames {which} "
                    f"are {gap:.3g} m apart (tolerance {self.closure_tol:.3g} m, exceeded by "
                    f"{gap - self.closure_tol:.3g} m)",
                    t=t,
                    step=step,
                    what="closure gap",
                    value=gap,
                    tolerance=self.closure_tol,
                )

    def _state_names(self, idx: Sequence[int] | np.ndarray) -> list[str]:
        model = self.robot.model
        xnames = ["x", "y", "theta"] + [model.names[j] for j in range(2, model.njoints)]
        names = xnames + [f"eta.{n}" for n in self.robot.eta_names]
        return [names[i] if i < len(names) else str(i) for i in idx]
