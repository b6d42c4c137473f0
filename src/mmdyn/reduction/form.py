"""The ``S(q) = S₀ R_b(θ)`` form of a reduction, as plain arrays for :mod:`mmdyn.fast`.

Every built-in velocity map is a **constant** ``S₀`` (the body-frame map) times a rotation
``R_b`` of the world-frame base columns (identity unless an omni base uses world-frame
velocities; ``η_b = R_b η``).  :func:`fast_form` finds that form; :func:`mmdyn.fast.compile`
takes it and builds the compiled reduced dynamics.
"""

from __future__ import annotations

import numpy as np

from .maps import Reduction
from .passive import PassiveForces
from .wheels import OmniDrive

__all__ = ["fast_form"]


def fast_form(
    reduction: Reduction, passive: PassiveForces | None = None
) -> tuple[np.ndarray, tuple[int, int, int, int] | None] | None:
    """``(S0, rot)`` if ``S(q) = S0 R_b(θ)`` (see the module doc), else None.

    ``rot`` is ``(ix, iy, itheta, cos_q_index)`` for world-frame omni bases, or None.
    None, too, when the model has passive spring–damper joints (``passive``, :mod:`.passive`):
    the compiled kernels have no passive force, so the numpy path runs.
    """
    if passive is not None and len(passive):
        return None
    rot = None
    for m in reduction.maps:
        if m.constant:
            continue
        if isinstance(m, OmniDrive) and m.frame == "world" and rot is None:
            cols = reduction.eta_slice(m)
            rot = (int(cols[0]), int(cols[1]), int(cols[2]), int(m._c))
        else:
            return None
    S0 = np.zeros((reduction.nv, reduction.n_eta))
    for m, cols in zip(reduction.maps, reduction._eta_idx):
        if m.constant:
            block = m.S(None)  # type: ignore[arg-type]  # a constant map ignores q
        else:  # the world-frame omni base (the only non-constant map the loop above lets through)
            assert isinstance(m, OmniDrive)
            block = np.vstack([np.eye(3), m._W])
        S0[np.ix_(m.v_idx, cols)] = block
    return S0, rot
