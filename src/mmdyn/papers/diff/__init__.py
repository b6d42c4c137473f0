"""The diff paper (Pérez-Fuentevilla et al.: "Control de un robot manipulador móvil de dos
grados de libertad"), on mmdyn's public API.

* :mod:`.model` — the appendix as printed: D (A.1), C (A.2), G (A.3), S (9), B (10), (11)
  (:class:`PaperDiffModel`);
* :mod:`.control` — the leader-follower law (14)-(18), Tables 2-4, the stability conditions
  (30)-(31) (:class:`DiffGains`, :class:`DiffLeaderFollower`, :func:`stability_conditions`);
* :mod:`.reference` — the references: IK (5) from z_ef,d and ψ_ef,d, paths (33)-(35)
  (:func:`diff_paper_reference`, :class:`ArmGeometry`);
* :mod:`.scenario` — the paper's runs (:class:`DiffScenario`);
* :mod:`.case` — the cases, one class (:class:`DiffCase`): gains, metrics, runs, claims, figures;
* :mod:`.figures` — the workspace, trajectory and stability figures; :mod:`.mpc` — the MPC
  cases (:class:`DiffMPC`).

Light to import: each name loads its module on first access.
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import Any

#: name → the module (relative) that defines it, imported on first access.
_EXPORTS = {name: sub for sub, names in {
    ".model": ("DiffParams", "PaperDiffModel"),
    ".control": ("DiffGains", "DiffLeaderFollower", "PAPER_DIFF_GAINS", "StabilityConditions", "stability_conditions"),
    ".reference": ("ArmGeometry", "DIFF_TRAJECTORIES", "DiffReference", "diff_paper_reference"),
    ".scenario": ("DIFF_OFFSET", "DiffScenario"),
    ".case": ("DIFF_BAND", "DiffCase", "diff_metrics", "diff_parameters"),
    ".mpc": ("DiffMPC",),
}.items() for name in names}  # fmt: skip

__all__ = [
    "ArmGeometry",
    "DIFF_BAND",
    "DIFF_OFFSET",
    "DIFF_TRAJECTORIES",
    "DiffCase",
    "DiffGains",
    "DiffLeaderFollower",
    "DiffMPC",
    "DiffParams",
    "DiffReference",
    "DiffScenario",
    "PAPER_DIFF_GAINS",
    "PaperDiffModel",
    "StabilityConditions",
    "diff_metrics",
    "diff_parameters",
    "diff_paper_reference",
    "stability_conditions",
]


def __getattr__(name: str) -> Any:
    """Load a name (or a submodule) of this package on first access (PEP 562), so that the
    package is light to import."""
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name], __name__), name)
    elif importlib.util.find_spec(f"{__name__}.{name}") is not None:
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


# fmt: skip
