"""Which input made the forward dynamics overflow: a named error instead of a silent NaN.

:meth:`mmdyn.MobileManipulator.eta_dot` checks its *result* once (``np.isfinite(...).all()``,
the only cost on the hot path); only when η̇ is not finite although q, η and τ are does it
call :func:`eta_dot_overflow`, which re-evaluates the terms of
``D̄ η̇ = P τ - C̄η - Ḡ`` and blames the one that leaves the floating-point range
(|x| ≤ 1.8e308):

* ``P τ`` — a torque entry too large (``quantity="tau"``);
* ``C̄η`` — quadratic in η: a reduced velocity too large (``quantity="eta"``), at
  about |η| > 1e154 already;
* neither, but the solve ``D̄⁻¹(…)`` overflows — the larger of the two is blamed.

A 1e300 torque is blamed on the torque, not on D̄ (whose entries depend on q only).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .exceptions import NumericOverflowError

__all__ = ["eta_dot_overflow", "largest"]

#: What is physically plausible, for the advice in the messages.
_PLAUSIBLE = "a physical robot's torques are below about 1e4 N·m and its reduced velocities below 1e3"


def largest(values: np.ndarray, names: Sequence[str]) -> tuple[int, str, float]:
    """(index, name, value) of the entry of largest magnitude (NaN/inf first)."""
    values = np.asarray(values, dtype=float)
    mag = np.where(np.isfinite(values), np.abs(values), np.inf)
    k = int(np.argmax(mag))
    name = names[k] if k < len(names) else str(k)
    return k, name, float(values[k])


def terms_overflow(
    robot: Any, q: np.ndarray, eta: np.ndarray, tau: np.ndarray, *, where: str = "eta_dot"
) -> NumericOverflowError | None:
    """The error naming the input at fault when ``P τ`` or ``C̄η`` at (q, η, τ) is not finite
    (or, with neither, the larger of them), or None if every term is finite and small enough
    that D̄⁻¹ of their sum is finite."""
    with np.errstate(all="ignore"):
        t = robot.dynamics.terms(q, eta, coriolis_matrix=False)
        ptau = t.P @ tau
        ceta = np.asarray(t.Ceta, dtype=float)
        D = np.asarray(t.D, dtype=float)
    ki, tname, tval = largest(tau, robot.actuator_names)
    ke, ename, evalue = largest(eta, robot.eta_names)
    eunit = robot.eta_units[ke] if ke < len(robot.eta_units) else ""
    tau_msg = (
        f"{where}: the torque {tname} = {tval:.4g} N·m is too large — it drives η̇ = D̄⁻¹(P τ - C̄η - Ḡ) out "
        f"of the floating-point range (|x| ≤ 1.8e308), so η̇ would be inf/NaN; {_PLAUSIBLE}: check the "
        f"controller (gains, saturation limits=...) or the torque you passed"
    )
    eta_msg = (
        f"{where}: the reduced velocity {ename} = {evalue:.4g} {eunit} is too large — the velocity-product "
        f"terms C̄η (quadratic in η) leave the floating-point range (|x| ≤ 1.8e308), so η̇ would be inf/NaN; "
        f"{_PLAUSIBLE}: check the state you passed (or the run that produced it)"
    )
    if not np.isfinite(D).all():
        bad = np.flatnonzero(~np.isfinite(np.ravel(q))).tolist()
        return NumericOverflowError(
            f"{where}: the reduced inertia D̄ is not finite at this configuration (q entries {bad} non-finite); check q",
            quantity="q",
        )
    if not np.isfinite(ptau).all():
        return NumericOverflowError(tau_msg, quantity="tau", name=tname, value=tval)
    if not np.isfinite(ceta).all():
        return NumericOverflowError(eta_msg, quantity="eta", name=ename, value=evalue)
    with np.errstate(all="ignore"):
        rhs = ptau - ceta
        try:
            res = np.linalg.solve(D, rhs)
        except np.linalg.LinAlgError:
            res = np.full(rhs.shape, np.nan)
    if np.isfinite(rhs).all() and np.isfinite(res).all():
        return None
    if np.max(np.abs(ptau)) >= np.max(np.abs(ceta)):
        return NumericOverflowError(tau_msg, quantity="tau", name=tname, value=tval)
    return NumericOverflowError(eta_msg, quantity="eta", name=ename, value=evalue)


def eta_dot_overflow(robot: Any, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> NumericOverflowError:
    """The error for a non-finite η̇ from finite ``q``, ``η``, ``τ`` (see the module docstring)."""
    err = terms_overflow(robot, q, eta, tau)
    if err is not None:
        return err
    return NumericOverflowError(
        "eta_dot: the forward dynamics returned a non-finite η̇ from finite q, η and τ although every term is "
        "finite; the reduced inertia D̄ is nearly singular at this q — check the description's masses and inertias",
        quantity="D",
    )
