"""The numbers the report puts next to the papers' claims.

All metrics are plain dicts of floats/lists (JSON-able), SI units, and say over which
time window they are taken (``after_s``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..simulation import SimulationResult

__all__ = ["torque_metrics"]


def torque_metrics(result: SimulationResult, limits: ArrayLike | None = None, after: float = 1.0) -> dict:
    """Peak |τ| per actuator (applied and commanded), overall and after ``after`` s."""
    tau, cmd = result.tau, result.tau_cmd
    late = result.t >= after
    out = {
        "actuators": list(result.actuator_names),
        "peak_abs_tau": np.abs(tau).max(axis=0).tolist(),
        "peak_abs_tau_max": float(np.abs(tau).max()),
        "peak_abs_tau_time_s": result.t[np.argmax(np.abs(tau).max(axis=1))].item(),
        "peak_abs_tau_cmd_max": float(np.abs(cmd).max()),
        f"peak_abs_tau_after_{after:g}s": np.abs(tau[late]).max(axis=0).tolist() if late.any() else None,
        f"peak_abs_tau_after_{after:g}s_max": float(np.abs(tau[late]).max()) if late.any() else None,
    }
    if limits is not None:
        lim = np.asarray(limits, dtype=float)
        sat = np.abs(cmd) > lim
        out["saturated_fraction"] = float(np.mean(sat.any(axis=1)))
        out["limits"] = lim.tolist()
    return out
