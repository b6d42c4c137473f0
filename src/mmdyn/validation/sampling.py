"""Seeded random, physically valid parameters for the two papers' robots.

The tables set several parameters to zero (diff: p_x, p_y, L_x; omni: some CoM offsets
and products of inertia), so validating at the tables' values alone would not exercise
those terms' signs and axes.  These samplers draw every parameter the papers' models use
from wide ranges, keep lengths and masses positive, keep the omni parallelogram closed
(l3 = l1), and draw inertias that are positive definite and satisfy the triangle
inequality (the diff paper takes its inertias diagonal, so those stay diagonal).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["random_inertia", "random_diff_params", "random_omni_params", "random_params"]


def random_inertia(rng: np.random.Generator, scale: float, *, diagonal: bool = False) -> dict[str, float]:
    """A random physically valid inertia tensor (kg·m²) as URDF entries.

    Principal moments a, b ~ U(0.2, 1)·scale and c ~ U(|a-b|, a+b) satisfy every triangle
    inequality; a random rotation (unless ``diagonal``) gives products of inertia.
    """
    a, b = rng.uniform(0.2, 1.0, size=2) * scale
    lo, hi = abs(a - b), a + b
    c = rng.uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo))
    lam = rng.permutation([a, b, c])
    if diagonal:
        tensor = np.diag(lam)
    else:
        rot = Rotation.random(random_state=rng).as_matrix()
        tensor = rot @ np.diag(lam) @ rot.T
    return {
        "ixx": float(tensor[0, 0]), "iyy": float(tensor[1, 1]), "izz": float(tensor[2, 2]),
        "ixy": float(tensor[0, 1]), "ixz": float(tensor[0, 2]), "iyz": float(tensor[1, 2]),
    }  # fmt: skip


def random_diff_params(rng: np.random.Generator) -> dict:
    """Overrides for ``mmdyn.load("diff", params=...)``."""
    L1, L2 = rng.uniform(0.2, 0.6), rng.uniform(0.15, 0.5)
    link = []
    for length in (L1, L2):
        link.append(
            {
                "mass": rng.uniform(0.3, 3.0),
                "length": length,
                "com": rng.uniform(0.1, 0.9) * length,
                **random_inertia(rng, 0.02, diagonal=True),
            }
        )
    return {
        "chassis": {"mass": rng.uniform(3.0, 20.0), **random_inertia(rng, 0.1, diagonal=True),
                    "p_x": rng.uniform(-0.05, 0.05), "p_y": rng.uniform(-0.05, 0.05), "p_z": rng.uniform(-0.01, 0.01),
                    "height": rng.uniform(0.03, 0.1)},
        "wheels": {"radius": rng.uniform(0.03, 0.1), "half_track": rng.uniform(0.08, 0.3)},
        "arm": {"L_x": rng.uniform(-0.1, 0.1), "L_y": rng.uniform(-0.1, 0.15), "link1": link[0], "link2": link[1]},
        "gravity": rng.uniform(9.0, 10.0),
    }  # fmt: skip


def random_omni_params(rng: np.random.Generator, *, spin_inertia: float | None = None) -> dict:
    """Overrides for ``mmdyn.load("omni", params=...)`` (wheel directions stay Ā's (20))."""
    l1 = rng.uniform(0.1, 0.3)
    arm = {"l_mx": rng.uniform(-0.15, 0.15), "l_mz": rng.uniform(0.02, 0.1), "l1": l1, "l2": rng.uniform(0.03, 0.1),
           "l3": l1, "l4": rng.uniform(0.1, 0.35), "l5": rng.uniform(0.03, 0.1)}  # fmt: skip
    for i in range(1, 6):
        arm[f"link{i}"] = {"mass": rng.uniform(0.05, 1.0), "com_x": rng.uniform(-0.1, 0.15),
                           "com_z": rng.uniform(-0.03, 0.03), **random_inertia(rng, 2e-3)}  # fmt: skip
    J = rng.uniform(1e-4, 2e-3) if spin_inertia is None else spin_inertia
    izz = rng.uniform(0.05, 0.5)
    return {
        "chassis": {"mass": rng.uniform(5.0, 20.0), "izz": izz, "ixx": izz, "iyy": izz},
        "wheels": {"radius": rng.uniform(0.04, 0.1), "lever": rng.uniform(0.15, 0.35), "spin_inertia": J},
        "arm": arm,
        "gravity": rng.uniform(9.0, 10.0),
    }


def random_params(robot: str, rng: np.random.Generator) -> dict:
    """Random overrides for the built-in robot ``robot`` ("diff" or "omni")."""
    return {"diff": random_diff_params, "omni": random_omni_params}[robot](rng)
