"""The omni paper (Villarreal-Cervantes et al.: "Modelo dinámico acoplado y control de un
manipulador paralelo móvil omnidireccional"), on mmdyn's public API.

* :mod:`.model` — the appendix as printed: M, C, G of (23), Ā (20), H, (26)
  (:class:`PaperOmniModel`; its compiled twin is ``mmdyn.fast``'s ``omni_paper_twin``);
* :mod:`.control` — computed torque (33), Table I (:class:`OmniGains`,
  :class:`OmniComputedTorque`, :func:`closed_loop_matrix` of (34));
* :mod:`.reference` — the joint-space reference (39)-(44) (:func:`omni_paper_reference`);
* :mod:`.stability` — Lyapunov P of (36)-(38), V(z(t)), the linear closed loop;
* :mod:`.scenario` — the paper's run (:class:`OmniScenario`);
* :mod:`.case` — the case, one class (:class:`OmniCase`): gains, metrics, runs, claims, figures;
* :mod:`.figures` — Figs. 3, 4 and V(z(t)); :mod:`.mpc` — the MPC case (:class:`OmniMPC`).

Light to import: each name loads its module on first access.
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import Any

#: name → the module (relative) that defines it, imported on first access.
_EXPORTS = {name: sub for sub, names in {
    ".model": ("OmniParams", "PaperOmniModel"),
    ".control": ("OmniComputedTorque", "OmniGains", "closed_loop_matrix"),
    ".reference": ("JointSpaceReference", "omni_paper_reference"),
    ".stability": ("linear_closed_loop", "lyapunov_values", "omni_lyapunov"),
    ".scenario": ("OmniScenario",),
    ".case": ("OMNI_COORDS", "OmniCase", "omni_metrics", "omni_parameters", "omni_stability_margin"),
    ".mpc": ("OMNI_TUNED", "OmniMPC"),
}.items() for name in names}  # fmt: skip

__all__ = [
    "JointSpaceReference",
    "OMNI_COORDS",
    "OMNI_TUNED",
    "OmniCase",
    "OmniComputedTorque",
    "OmniGains",
    "OmniMPC",
    "OmniParams",
    "OmniScenario",
    "PaperOmniModel",
    "closed_loop_matrix",
    "linear_closed_loop",
    "lyapunov_values",
    "omni_lyapunov",
    "omni_metrics",
    "omni_paper_reference",
    "omni_parameters",
    "omni_stability_margin",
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
