r"""Closed-loop simulation: a robot, a controller, optionally a different plant.

:func:`simulate` — fixed-step classical RK4 with the control held constant over each step
(zero-order hold: the controller samples the (noisy) state at ``t_k`` and its torque is
applied over ``[t_k, t_k + dt)``, as a digital controller does).  Observers are told
about every step; a divergence (NaN/inf, runaway velocities, loop-closure drift) stops
the run with :class:`~mmdyn.exceptions.SimulationDivergedError` saying when and what; a
tqdm progress bar shows long runs (``progress=False`` hides it).  A step that overflows
(a huge torque, runaway velocities) or meets a singular plant inertia D̄ is explained by
:func:`~.failure.step_failure`: the time, the step and the quantity at fault.

Before allocating, :func:`simulate` estimates the run's size: more than ``max_steps``
(default :data:`MAX_STEPS` = 10⁸) steps, or result arrays (t, x, q, η, τ, τ_cmd) over
``max_bytes`` (default :data:`MAX_BYTES` = 2 GiB; about as much again is needed while
running), is refused with :class:`~mmdyn.exceptions.ResourceLimitError` giving the
estimate; pass a larger ``max_steps=``/``max_bytes=`` to run it anyway.

:func:`simulate_continuous` — the adaptive cross-check: ``scipy.integrate.solve_ivp``
with the control evaluated continuously, ``τ(t) = controller(t, q(t), η(t))``.

Both return a :class:`~.result.SimulationResult`.  Conventions: t in s, the state is the
tree coordinates ``x`` and ``η`` (:mod:`.step`); ``q0`` is a Pinocchio configuration
(``robot.configuration(x, y, θ, joints=[...])``), ``eta0`` the initial η (default 0).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..dynamics import check_configuration, check_vector
from ..exceptions import (
    DimensionError,
    MmdynError,
    ResourceLimitError,
    SimulationDivergedError,
    SimulationSetupError,
)
from ..fast import as_step, closed_loop, step_for
from ..optional import require
from .failure import step_failure
from .monitor import DivergenceMonitor
from .noise import MeasurementNoise
from .observers import Observer
from .result import SimulationResult
from .step import StateRate, ZOHStep

if TYPE_CHECKING:
    from numpy.typing import ArrayLike
    from tqdm import tqdm as ProgressBar

    from ..control.base import Controller
    from ..fast import ClosedLoop
    from ..robot import MobileManipulator
    from .coordinates import TreeCoordinates

    #: What ``simulate`` runs: a :class:`~mmdyn.control.Controller` (``control`` gives the applied
    #: and the commanded torque) or any ``controller(t, q, eta) -> tau``.
    ControlLaw = Controller | Callable[[float, np.ndarray, np.ndarray], ArrayLike]
    #: A step function ``step(s, tau) -> s_next``.
    StepFunction = Callable[[np.ndarray, np.ndarray], np.ndarray]

__all__ = ["simulate", "simulate_continuous", "MAX_STEPS", "MAX_BYTES"]

#: Default cap on a run's number of steps (``simulate(..., max_steps=)``).
MAX_STEPS = 10**8
#: Default cap on a run's result arrays, bytes (``simulate(..., max_bytes=)``): 2 GiB.
MAX_BYTES = 2 * 1024**3


def _size(nbytes: float) -> str:
    for unit, scale in (("TiB", 1024**4), ("GiB", 1024**3), ("MiB", 1024**2), ("KiB", 1024)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{nbytes:.0f} B"


def _check_times(**values: Any) -> None:
    for name, val in values.items():
        try:
            ok = math.isfinite(float(val)) and float(val) > 0
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise SimulationSetupError(f"{name} must be a positive number of seconds, got {val!r}")


def _check_size(steps: float, rows: float, per_row: int, max_steps: float, max_bytes: float, what: str) -> None:
    """Refuse a run of ``steps`` steps whose arrays have ``rows`` rows of ``per_row`` floats."""
    nbytes = 8.0 * per_row * rows
    if steps > max_steps:
        raise ResourceLimitError(
            f"{what} is {steps:.4g} steps, over the cap max_steps = {max_steps:.4g} (its result arrays would take "
            f"about {_size(nbytes)}); use a larger dt or a shorter t_final, or raise the cap with "
            f"max_steps=...",
            steps=int(min(steps, 2**62)),
            nbytes=int(min(nbytes, 2**62)),
            cap="max_steps",
        )
    if nbytes > max_bytes:
        raise ResourceLimitError(
            f"{what} is {steps:.4g} steps; their result arrays ({per_row} numbers per step: t, x, q, η, τ, τ_cmd) "
            f"would take about {_size(nbytes)} (and about as much again while running), over the cap "
            f"max_bytes = {_size(max_bytes)}; use a larger dt or a shorter t_final, or raise the cap with "
            f"max_bytes=...",
            steps=int(min(steps, 2**62)),
            nbytes=int(min(nbytes, 2**62)),
            cap="max_bytes",
        )


def _step_failed(
    exc: Exception,
    robot: MobileManipulator,
    plant: Any,
    coords: TreeCoordinates,
    s: np.ndarray,
    tau: np.ndarray,
    dt: float,
    t: float,
    k: int,
) -> SimulationDivergedError:
    """The error to raise for a step that raised ``exc`` (see :mod:`.failure`)."""
    err = step_failure(robot, plant, coords, s, tau, dt, t, k)
    if err is not None:
        return err
    return SimulationDivergedError(
        f"simulation failed at t = {t:.6g} s (step {k}): {exc}", t=t, step=k, what=type(exc).__name__
    )


def _control(controller: ControlLaw, t: float, q: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if hasattr(controller, "control"):
        tau, cmd = controller.control(t, q, eta)
    else:
        tau = controller(t, q, eta)
        cmd = tau
    return np.asarray(tau, dtype=float), np.asarray(cmd, dtype=float)


def _controller_call(
    controller: ControlLaw,
) -> Callable[[float, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """``f(t, q, eta) -> (tau, cmd)`` for the controller, resolved once (hot loop)."""
    control = getattr(controller, "control", None)
    if control is None:
        return lambda t, q, eta: _control(controller, t, q, eta)
    return control


@functools.cache
def _weights(n: int) -> np.ndarray:
    """2⁻⁴⁰ each: ``τ · w`` is finite iff every τ_i is (NaN/inf propagate) and cannot overflow
    (|τ_i| ≤ 1.8e308), so a huge but finite torque passes this test without a warning."""
    return np.full(n, 2.0**-40)


def _check_torque(tau: np.ndarray, robot: MobileManipulator, t: float, step: int, w: np.ndarray | None = None) -> None:
    if tau.ndim != 1 or tau.shape[0] != robot.B.shape[1]:
        raise DimensionError(
            f"the controller returned a torque of shape {tau.shape} at t = {t:.6g} s; the robot has "
            f"{robot.nu} actuators {list(robot.actuator_names)}"
        )
    if w is None:
        w = _weights(tau.shape[0])
    if not math.isfinite(tau.dot(w)) and not np.isfinite(tau).all():  # the cheap test first
        bad = [robot.actuator_names[i] for i in np.flatnonzero(~np.isfinite(tau))]
        raise SimulationDivergedError(
            f"simulation diverged at t = {t:.6g} s (step {step}): the controller returned non-finite torques for {bad}",
            t=t,
            step=step,
            what="non-finite torque",
        )


def _compiled_loop(
    controller: ControlLaw,
    step: StepFunction,
    noise: MeasurementNoise | None,
    observers: Sequence[Observer],
    closed_loop_wanted: bool | None,
) -> ClosedLoop | None:
    """The compiled closed loop (:func:`mmdyn.fast.closed_loop` decides) when nothing observes
    or perturbs the run and the caller did not ask for the general loop; else None."""
    if closed_loop_wanted is False or noise is not None or observers:
        return None
    law = getattr(controller, "compiled", None)
    return closed_loop(step, law() if callable(law) else None)


def _run_compiled(
    loop: ClosedLoop,
    robot: MobileManipulator,
    plant: Any,
    monitor: DivergenceMonitor,
    T: np.ndarray,
    s: np.ndarray,
    X: np.ndarray,
    Q: np.ndarray,
    E: np.ndarray,
    U: np.ndarray,
    Uc: np.ndarray,
    bar: ProgressBar,
    chunk: int,
) -> np.ndarray:
    """Run the compiled closed loop and fill X, Q, E, U, Uc; returns the final state."""
    nx, nq, nu = X.shape[1], Q.shape[1], U.shape[1]
    ns = nx + E.shape[1]

    def failure(state: np.ndarray, tau: np.ndarray, k: int) -> SimulationDivergedError | None:
        # why: the torque, the velocities or the plant's D̄
        return step_failure(robot, loop.step.robot, monitor.coords, state, tau, loop.step.dt, float(T[k]), k)

    rec, final = loop.run(monitor, T, s, failure, bar.update, chunk, robot.actuator_names)
    X[:], E[:], Q[:] = rec[:, :nx], rec[:, nx:ns], rec[:, ns : ns + nq]
    U[:], Uc[:] = rec[:, ns + nq : ns + nq + nu], rec[:, ns + nq + nu :]
    return final


def _initial(robot: MobileManipulator, q0: ArrayLike, eta0: ArrayLike | None) -> tuple[np.ndarray, np.ndarray]:
    q0 = robot.close(check_configuration(robot.model, q0, "q0"))
    eta0 = np.zeros(robot.n_eta) if eta0 is None else check_vector(eta0, robot.n_eta, "eta0")
    return q0, eta0


def _scalars(info: dict[str, Any] | None) -> dict[str, Any]:
    """The JSON-simple entries of ``info`` (paths and configurations stay out of the metadata)."""
    return {k: v for k, v in (info or {}).items() if isinstance(v, (str, int, float, bool)) or v is None}


def _describe(obj: object) -> str:
    if obj is None:
        return "robot"
    name = getattr(obj, "name", None)
    return f"{type(obj).__name__}({name})" if name else type(obj).__name__


def simulate(
    robot: MobileManipulator,
    controller: ControlLaw,
    *,
    t_final: float,
    dt: float,
    q0: ArrayLike,
    eta0: ArrayLike | None = None,
    plant: Any = None,
    noise: MeasurementNoise | None = None,
    observers: Sequence[Observer] = (),
    progress: bool = False,
    desc: str | None = None,
    info: dict[str, Any] | None = None,
    drift_tol: float = 1e-6,
    max_speed: float = 1e3,
    step: StepFunction | None = None,
    closed_loop: bool | None = None,
    max_steps: int = MAX_STEPS,
    max_bytes: float = MAX_BYTES,
) -> SimulationResult:
    """Run ``controller`` on ``plant`` (default: ``robot``) from ``(q0, eta0)`` for ``t_final`` s.

    Args:
        robot: the robot (kinematics; default plant).
        controller: ``controller(t, q, eta) -> tau`` (or a :class:`~mmdyn.control.Controller`,
            whose commanded torque before saturation is recorded too).
        t_final, dt: duration and step (s); ``t_final`` must be a whole number of steps.
        plant: dynamics to integrate (``eta_dot(q, eta, tau)``), if not the robot's.
        noise: :class:`MeasurementNoise` on what the controller sees.
        observers: told ``start``/``update``/``close`` (close also on failure).
        progress: show a tqdm progress bar (``desc`` labels it).
        info: extra entries for the observers' ``start`` info and the result's meta.
        drift_tol, max_speed: divergence thresholds (:class:`~.monitor.DivergenceMonitor`).
        step: a replacement for the step function ``step(s, tau) -> s_next`` (default:
            :class:`mmdyn.fast.FastZOHStep` when the plant — the robot, or a copy of it with other
            inertias — has a compiled form, else :class:`~.step.ZOHStep`; both compute the
            same RK4 step).
        closed_loop: False forces the general loop; by default the compiled closed loop
            (:mod:`mmdyn.fast.loop`) runs whenever it applies (no observers or noise, a compiled
            law whose model is the plant or a copy with other inertias, the fast step) — same
            results, less Python.
        max_steps, max_bytes: caps checked before anything is allocated (defaults
            :data:`MAX_STEPS` = 10⁸ steps, :data:`MAX_BYTES` = 2 GiB of result arrays);
            over either, :class:`~mmdyn.exceptions.ResourceLimitError` gives the estimate.

    Raises :class:`~mmdyn.exceptions.SimulationSetupError` for a non-positive or non-finite
    ``dt``/``t_final``, :class:`~mmdyn.exceptions.DimensionError` for a ``q0``/``eta0`` of
    the wrong size, :class:`~mmdyn.exceptions.SimulationDivergedError` (time, step, what)
    for a run that blows up.
    """
    _check_times(t_final=t_final, dt=dt)
    t_final, dt = float(t_final), float(dt)
    ratio = t_final / dt
    per_row = 1 + robot.nv + robot.nq + robot.n_eta + 2 * robot.nu
    _check_size(ratio, ratio + 1, per_row, max_steps, max_bytes, f"t_final = {t_final:g} s at dt = {dt:g} s")
    n = int(round(ratio))
    if n < 1 or abs(n * dt - t_final) > 1e-9 * max(1.0, t_final):
        raise SimulationSetupError(f"t_final = {t_final} s is not a whole number of steps dt = {dt} s")
    q0, eta0 = _initial(robot, q0, eta0)
    rate = StateRate(robot, plant)
    coords = rate.coords
    nx = rate.nx
    if step is None:
        step = step_for(robot, plant, dt) or ZOHStep(rate, dt)
    q_of = getattr(step, "q_of", coords.to_q)  # the step's own q(s): shares the controller's evaluation
    monitor = DivergenceMonitor(robot, coords, drift_tol=drift_tol, max_speed=max_speed)
    fast_step = as_step(step)
    if fast_step is not None:
        fast_step.watch(monitor)  # the step's last kernel runs the compiled checks: not twice

    T = np.arange(n + 1) * dt
    prepare = getattr(controller, "prepare", None)
    if callable(prepare):
        prepare(T)  # references evaluated once, vectorised, on the time grid
    X = np.empty((n + 1, nx))
    Q = np.empty((n + 1, robot.nq))
    E = np.empty((n + 1, robot.n_eta))
    U = np.empty((n + 1, robot.nu))
    Uc = np.empty((n + 1, robot.nu))
    s = np.concatenate([coords.from_q(q0), eta0])
    monitor.check(0.0, 0, s)  # an initial η beyond max_speed is refused before the run
    q = q0
    limits = getattr(controller, "limits", None)
    meta = {
        "method": "rk4-zoh",
        "dt": float(dt),
        "t_final": float(n * dt),
        "steps": n,
        "robot": robot.name,
        "plant": _describe(plant),
        "controller": type(controller).__name__,
        "controller_model": _describe(
            getattr(controller, "model", None) if getattr(controller, "model", None) is not robot else None
        ),
        "noise": noise.as_dict() if noise is not None else None,
        "saturation": limits.tolist() if limits is not None else None,
        **_scalars(info),
    }
    tqdm = require("tqdm.auto", feature="mmdyn.simulation.simulate", extra="sim").tqdm

    control = _controller_call(controller)
    w = _weights(robot.nu)
    started = []
    t0 = time.perf_counter()
    bar = tqdm(total=n, desc=desc or robot.name, unit="step", disable=not progress, mininterval=0.5, leave=False)
    chunk = max(1, n // 200)
    try:
        for ob in observers:
            ob.start(robot, {"dt": float(dt), "t_final": float(n * dt), **(info or {})})
            started.append(ob)
        compiled = _compiled_loop(controller, step, noise, observers, closed_loop)
        if compiled is not None:
            meta["loop"] = "compiled"
            _run_compiled(compiled, robot, plant, monitor, T, s, X, Q, E, U, Uc, bar, chunk)
        for k in range(n if compiled is None else 0):
            t = T[k]
            eta = s[nx:]
            if noise is not None:
                qm, em = noise.measure(robot, coords, s[:nx], eta)
            else:
                qm, em = q, eta
            tau, cmd = control(t, qm, em)
            _check_torque(tau, robot, t, k, w)
            X[k], Q[k], E[k], U[k], Uc[k] = s[:nx], q, eta, tau, cmd
            try:
                s = step(s, tau)
            except (SimulationDivergedError, DimensionError):
                raise
            except MmdynError as exc:  # e.g. "D̄ not positive definite": say why, when and what
                raise _step_failed(exc, robot, plant, coords, s, tau, dt, float(t), k) from exc
            monitor.check_after(T[k + 1], k + 1, s, None if fast_step is None else fast_step.problem)
            q = q_of(s)
            for ob in observers:
                ob.update(T[k + 1], q, s[nx:], tau)
            if (k + 1) % chunk == 0:
                bar.update(chunk)
        if compiled is None:
            eta = s[nx:]
            qm, em = noise.measure(robot, coords, s[:nx], eta) if noise is not None else (q, eta)
            tau, cmd = _control(controller, T[n], qm, em)
            _check_torque(tau, robot, T[n], n)
            X[n], Q[n], E[n], U[n], Uc[n] = s[:nx], q, eta, tau, cmd
    finally:
        bar.close()
        for ob in started:
            ob.close()
    meta["runtime_s"] = time.perf_counter() - t0
    return SimulationResult(T, X, Q, E, U, Uc, tuple(robot.eta_names), tuple(robot.actuator_names), meta)


def simulate_continuous(
    robot: MobileManipulator,
    controller: ControlLaw,
    *,
    t_final: float,
    q0: ArrayLike,
    eta0: ArrayLike | None = None,
    plant: Any = None,
    t_eval: ArrayLike | None = None,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = np.inf,
    progress: bool = False,
    desc: str | None = None,
    info: dict[str, Any] | None = None,
    drift_tol: float = 1e-6,
    max_steps: int = MAX_STEPS,
    max_bytes: float = MAX_BYTES,
) -> SimulationResult:
    """The adaptive cross-check: ``solve_ivp`` with continuous control τ(t, q(t), η(t)).

    ``t_eval``: output times (default: 1001 points over [0, t_final]; finite, increasing,
    within [0, t_final]).  Raises :class:`SimulationDivergedError` if the integrator fails
    or the state leaves the finite / closed-chain set; :class:`ResourceLimitError` if
    ``t_final / max_step`` exceeds ``max_steps`` or the output arrays ``max_bytes`` (as
    :func:`simulate`).
    """
    solve_ivp = require("scipy.integrate", feature="mmdyn.simulation.simulate_continuous", extra="sim").solve_ivp
    tqdm = require("tqdm.auto", feature="mmdyn.simulation.simulate_continuous", extra="sim").tqdm

    _check_times(t_final=t_final)
    if not (max_step > 0):
        raise SimulationSetupError(f"max_step must be a positive number of seconds (or inf), got {max_step!r}")
    per_row = 1 + robot.nv + robot.nq + robot.n_eta + 2 * robot.nu
    if t_eval is not None:
        t_eval = np.asarray(t_eval, dtype=float)
        if t_eval.ndim != 1 or not np.isfinite(t_eval).all() or np.any(np.diff(t_eval) <= 0) \
                or (t_eval.size and (t_eval[0] < 0 or t_eval[-1] > t_final)):  # fmt: skip
            raise SimulationSetupError(
                f"t_eval must be finite, strictly increasing times within [0, t_final = {t_final:g}] s"
            )
    rows = 1001 if t_eval is None else t_eval.size
    _check_size(
        float(t_final) / max_step,
        rows,
        per_row,
        max_steps,
        max_bytes,
        f"t_final = {float(t_final):g} s at max_step = {max_step:g} s",
    )
    q0, eta0 = _initial(robot, q0, eta0)
    rate = StateRate(robot, plant)
    coords, nx = rate.coords, rate.nx
    monitor = DivergenceMonitor(robot, coords, drift_tol=drift_tol)
    t_eval = np.linspace(0.0, t_final, 1001) if t_eval is None else np.asarray(t_eval, dtype=float)
    bar = tqdm(
        total=float(t_final),
        desc=desc or robot.name,
        unit="s",
        disable=not progress,
        leave=False,
        mininterval=0.5,
        bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s",
    )
    state = {"t": 0.0}

    def f(t: float, s: np.ndarray) -> np.ndarray:
        if not np.all(np.isfinite(s)):
            raise SimulationDivergedError(
                f"simulation diverged at t = {t:.6g} s: non-finite state", t=t, step=-1, what="non-finite state"
            )
        q = coords.to_q(s[:nx])
        tau, _ = _control(controller, t, q, s[nx:])
        _check_torque(tau, robot, t, -1)
        if progress and t > state["t"] + 0.01 * t_final:
            bar.update(t - state["t"])
            state["t"] = t
        try:
            return rate(s, tau)
        except (SimulationDivergedError, DimensionError):
            raise
        except MmdynError as exc:  # an overflow or a singular D̄ at this state: say when
            raise SimulationDivergedError(
                f"simulation diverged at t = {t:.6g} s: {exc}",
                t=t,
                step=-1,
                what=getattr(exc, "quantity", type(exc).__name__),
            ) from exc

    t0 = time.perf_counter()
    try:
        sol = solve_ivp(
            f,
            (0.0, float(t_final)),
            np.concatenate([coords.from_q(q0), eta0]),
            method=method,
            t_eval=t_eval,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
        )
    finally:
        bar.close()
    if not sol.success:
        t_fail = float(sol.t[-1]) if sol.t.size else 0.0
        raise SimulationDivergedError(
            f"the adaptive integrator ({method}) stopped at t = {t_fail:.6g} s of {t_final:g} s: {sol.message}",
            t=t_fail,
            step=-1,
            what="integrator failure",
        )
    S = sol.y.T
    X, E = S[:, :nx], S[:, nx:]
    Q = np.array([coords.to_q(x) for x in X])
    U = np.empty((len(sol.t), robot.nu))
    Uc = np.empty_like(U)
    for k, (t, s) in enumerate(zip(sol.t, S)):
        monitor.check(float(t), k, s)
        U[k], Uc[k] = _control(controller, float(t), Q[k], E[k])
        _check_torque(U[k], robot, float(t), k)
    meta = {
        "method": f"solve_ivp-{method}",
        "rtol": rtol,
        "atol": atol,
        "t_final": float(t_final),
        "robot": robot.name,
        "plant": _describe(plant),
        "controller": type(controller).__name__,
        "nfev": int(sol.nfev),
        "runtime_s": time.perf_counter() - t0,
        **_scalars(info),
    }
    return SimulationResult(sol.t, X, Q, E, U, Uc, tuple(robot.eta_names), tuple(robot.actuator_names), meta)
