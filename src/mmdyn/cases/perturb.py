r"""Beyond the papers: how the error bounds degrade with a wrong model, saturation, noise.

For each robot, the paper scenario is re-run with (cumulatively documented variants):

* **exact** — the controller's model is the plant (the nominal run);
* **model ±10 %** — the controller's model has every body's mass *and* inertia tensor
  scaled by 1 ± 10 % (a seeded random sign per body, listed in the report), the plant
  is the true robot;
* **saturation** — torques clipped at ``robot.effort_limits`` (omni: the paper's 3 N·m;
  diff: 20 N·m wheels, 50 N·m arm, chosen — the paper gives none);
* **noise** — the controller sees the state with Gaussian noise: σ = 1 mm (x, y),
  1 mrad (angles), 10 mm/s and 10 mrad/s (η), seeded;
* **all three** together.

Durations are shorter than the paper runs to keep the reproduction fast (omni 60 s,
diff lemniscate 20 s; ``quick``: 6 s and 1 s).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..simulation import MeasurementNoise

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["perturbed_params", "VARIANTS", "NOISE", "PERTURBATION", "PERTURBATION_SEED"]

#: Relative error of the controller's masses and inertias.
PERTURBATION = 0.10
#: Seed of the per-body signs.
PERTURBATION_SEED = 20260415
#: The measurement noise of the robustness runs.
NOISE = dict(position=1e-3, angle=1e-3, linear_velocity=1e-2, angular_velocity=1e-2, seed=7)

#: (key, label, model error, saturation, noise)
VARIANTS = (
    ("exact", "exact model", False, False, False),
    ("model", "model ±10 %", True, False, False),
    ("saturation", "saturation at the effort limits", False, True, False),
    ("noise", "measurement noise", False, False, True),
    ("all", "all three", True, True, True),
)

_INERTIA_KEYS = ("mass", "ixx", "iyy", "izz", "ixy", "ixz", "iyz")


def _bodies(params: Mapping) -> list[tuple[str, ...]]:
    """Paths (in the parameter tree) of every body with a mass: chassis, arm links."""
    out = [("chassis",)]
    for k, v in params.get("arm", {}).items():
        if isinstance(v, Mapping) and "mass" in v:
            out.append(("arm", k))
    return out


def perturbed_params(
    robot: MobileManipulator, magnitude: float = PERTURBATION, seed: int = PERTURBATION_SEED
) -> tuple[dict[str, Any], dict[str, float]]:
    """Overrides for ``mmdyn.load(robot.name, params=...)`` scaling each body's mass and
    inertia by ``1 ± magnitude`` (random sign per body, seeded), and the factors used."""
    params = robot.description.params
    rng = np.random.default_rng(seed)
    overrides: dict[str, Any] = {}
    factors: dict[str, float] = {}
    for path in _bodies(params):
        node = params
        for key in path:
            node = node[key]
        f = 1.0 + magnitude * (1.0 if rng.random() < 0.5 else -1.0)
        factors[".".join(path)] = f
        target = overrides
        for key in path[:-1]:
            target = target.setdefault(key, {})
        target[path[-1]] = {k: float(node[k]) * f for k in _INERTIA_KEYS if k in node}
    wheels = params.get("wheels", {})
    if float(wheels.get("spin_inertia", 0.0)) > 0:
        f = 1.0 + magnitude * (1.0 if rng.random() < 0.5 else -1.0)
        factors["wheels.spin_inertia"] = f
        overrides["wheels"] = {"spin_inertia": float(wheels["spin_inertia"]) * f}
    return overrides, factors


def noise() -> MeasurementNoise:
    """The robustness runs' measurement noise (:data:`NOISE`, seeded)."""
    return MeasurementNoise(**NOISE)
