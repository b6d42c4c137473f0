"""Why a simulation step failed: the torque, the velocities or the plant's D̄, named.

The steps (:class:`mmdyn.fast.FastZOHStep`, the compiled closed loop, :class:`~.step.ZOHStep`)
only know that an RK4 stage could not be solved — D̄ "not positive definite" is what
the Cholesky factorisation reports when the stage state has overflowed to inf/NaN, which
blames D̄ for what a 1e300 torque did.  On that (rare) failure the runner calls
:func:`step_failure`, which re-runs the four stages of that one step in numpy from the
step's start state and held torque and says, with the time and step:

* the plant's D̄ is singular at the step's start state (or at a finite stage state):
  ``what="singular D̄"``, with the smallest eigenvalue and the η entry it moves;
* a stage overflowed, driven by the torque (``what="torque overflow"``) or by the
  velocity terms C̄η (``what="velocity overflow"``), whichever is larger at the start.

Nothing of this runs on a step that succeeds.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..exceptions import SimulationDivergedError
from ..overflow import largest

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..robot import MobileManipulator
    from .coordinates import TreeCoordinates

__all__ = ["step_failure"]


def _dynamics(plant: Any) -> Any:
    dyn = getattr(plant, "dynamics", plant)
    return dyn if callable(getattr(dyn, "terms", None)) else None


def step_failure(
    robot: MobileManipulator,
    plant: Any,
    coords: TreeCoordinates,
    s: ArrayLike,
    tau: ArrayLike,
    dt: float,
    t: float,
    step: int,
) -> SimulationDivergedError | None:
    """The error explaining a failed RK4 step from state ``s`` with torque ``tau`` held, or
    None when the numpy re-run of the step finds nothing wrong (the caller then reports the
    original error with the time and step)."""
    plant = robot if plant is None else plant
    dyn = _dynamics(plant)
    s = np.asarray(s, dtype=float)
    tau = np.asarray(tau, dtype=float)
    if dyn is None or not np.isfinite(s).all() or not np.isfinite(tau).all():
        return None
    nx = coords.nx
    eta_names, units = robot.eta_names, robot.eta_units
    where = f"simulation diverged at t = {t:.6g} s (step {step})"

    def evaluate(y: np.ndarray) -> tuple[np.ndarray | None, np.ndarray, np.ndarray, np.ndarray]:
        """(ẏ or None, D̄, P τ, C̄η) at stage state y (finite)."""
        with np.errstate(all="ignore"):
            x, eta = y[:nx], y[nx:]
            q = coords.to_q(x)
            terms = dyn.terms(q, eta, coriolis_matrix=False)
            D = np.asarray(terms.D, dtype=float)
            ptau = np.asarray(terms.P, dtype=float) @ tau
            ceta = np.asarray(terms.Ceta, dtype=float)
            if not np.isfinite(D).all():
                return None, D, ptau, ceta
            try:
                L = np.linalg.cholesky((D + D.T) / 2)
            except np.linalg.LinAlgError:
                return None, D, ptau, ceta
            etadot = np.linalg.solve(L.T, np.linalg.solve(L, ptau - ceta))
            xdot = coords.rates(x, robot.reduction.S(q) @ eta)
            return np.concatenate([xdot, etadot]), D, ptau, ceta

    def singular(D: np.ndarray, at: str) -> SimulationDivergedError:
        w, V = np.linalg.eigh((D + D.T) / 2)
        k = int(np.argmax(np.abs(V[:, 0])))
        return SimulationDivergedError(
            f"{where}: the plant's reduced inertia D̄ is not positive definite at {at} (smallest eigenvalue "
            f"{w[0]:.3g}, along the reduced velocity {eta_names[k]}): that motion moves no inertia — check the "
            f"plant's masses and inertias (a link with zero mass and inertia, or a wrong joint axis)",
            t=t,
            step=step,
            what="singular D̄",
            value=float(w[0]),
        )

    try:
        k0, D0, ptau0, ceta0 = evaluate(s)
    except Exception:  # noqa: BLE001 - a diagnosis must not hide the original error
        return None
    if not np.isfinite(D0).all():
        return None
    if k0 is None and np.isfinite(ptau0).all() and np.isfinite(ceta0).all():
        return singular(D0, "the state the step starts from")
    lam0 = float(np.linalg.eigvalsh((D0 + D0.T) / 2)[0])
    fault, kprev = None, k0
    with np.errstate(all="ignore"):
        for i, c in enumerate((0.5 * dt, 0.5 * dt, dt), start=2):
            if kprev is None or not np.isfinite(kprev).all():
                fault = i - 1
                break
            y = s + c * kprev
            if not np.isfinite(y).all():
                fault = i
                break
            try:
                kprev, D, _, _ = evaluate(y)
            except Exception:  # noqa: BLE001
                fault = i
                break
            if kprev is None:
                if np.isfinite(D).all() and np.abs(y[nx:]).max() < 1e150:
                    return singular(D, f"the RK4 stage {i} state (t + {c:.3g} s)")
                fault = i
                break
        else:
            if kprev is None or not np.isfinite(kprev).all():
                fault = 4
    if fault is None:
        return None
    _, tname, tval = largest(tau, robot.actuator_names)
    with np.errstate(all="ignore"):
        acc = k0[nx:] if k0 is not None else np.full(len(eta_names), np.inf)
    ka, aname, aval = largest(acc, eta_names)
    aunit = units[ka] + "²" if units[ka].endswith("/s") else units[ka] + "/s"
    atext = f"{aval:.4g} {aunit}" if np.isfinite(aval) else "inf/NaN"
    ke, ename, evalue = largest(s[nx:], eta_names)
    tail = (
        f"the RK4 stage {fault} of this step leaves the floating-point range (the stage state or its rate is "
        f"inf/NaN, which the solver reports as D̄ losing definiteness); D̄ itself is positive definite at the "
        f"step's start (smallest eigenvalue {lam0:.3g})"
    )
    pt = float(np.max(np.abs(ptau0))) if np.isfinite(ptau0).all() else np.inf
    ce = float(np.max(np.abs(ceta0))) if np.isfinite(ceta0).all() else np.inf
    if pt >= ce:
        return SimulationDivergedError(
            f"{where}: the held torque {tname} = {tval:.4g} N·m drives the acceleration {aname} to {atext} "
            f"and {tail}: the torque is the cause — saturate the controller (limits=...) or lower its "
            f"gains",
            t=t,
            step=step,
            what="torque overflow",
            value=abs(tval),
        )
    return SimulationDivergedError(
        f"{where}: the reduced velocity {ename} = {evalue:.4g} {units[ke]} makes the velocity terms C̄η "
        f"({ce:.4g}) drive the acceleration {aname} to {atext} and {tail}: the velocities run away "
        f"— use a smaller step dt or lower the gains",
        t=t,
        step=step,
        what="velocity overflow",
        value=abs(evalue),
    )
