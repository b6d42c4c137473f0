"""The divergence checks of a state, compiled: run inside the simulation step's last kernel
and by :class:`mmdyn.simulation.DivergenceMonitor` (which explains a non-zero code)."""

from __future__ import annotations

import numpy as np

from .kernel import HAVE_NUMBA, kernel

__all__ = ["NO_CHECKS", "all_finite", "problem"]


@kernel
def problem(s: np.ndarray, nx: int, mon: np.ndarray) -> int:
    """0 if state ``s`` is fine, else 1 (non-finite), 2 (|η_i| too large) or 3 (loop-closure
    drift), from the packed checks ``mon`` (:attr:`mmdyn.simulation.DivergenceMonitor.packed`):
    ``[max_speed, drift_tol, nd, ni, dep (nd), ind (ni), c (nd), G (nd × ni, by rows)]``,
    indices as floats (exact below 2⁵³)."""
    for i in range(s.shape[0]):
        if not np.isfinite(s[i]):
            return 1
    for i in range(nx, s.shape[0]):
        if abs(s[i]) > mon[0]:
            return 2
    nd, ni = int(mon[2]), int(mon[3])
    o_dep, o_ind, o_c, o_G = 4, 4 + nd, 4 + nd + ni, 4 + 2 * nd + ni
    for r in range(nd):
        acc = s[int(mon[o_dep + r])] - mon[o_c + r]
        for k in range(ni):
            acc -= mon[o_G + r * ni + k] * s[int(mon[o_ind + k])]
        if abs(acc) > mon[1]:
            return 3
    return 0


#: The packed checks of :func:`problem` that only test finiteness.
NO_CHECKS = np.array([np.inf, np.inf, 0.0, 0.0])


@kernel
def _all_finite(x: np.ndarray) -> bool:
    for v in x.flat:
        if not np.isfinite(v):
            return False
    return True


def all_finite(x: np.ndarray) -> bool:
    """Whether every entry of the float64 array ``x`` is finite (one compiled call; numpy's
    ``isfinite(x).all()`` without numba)."""
    if HAVE_NUMBA and x.dtype == np.float64:
        return bool(_all_finite(x))
    return bool(np.isfinite(x).all())
