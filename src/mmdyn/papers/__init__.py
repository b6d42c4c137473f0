"""The two papers mmdyn reproduces, each a package of its own on the core's public API.

* :mod:`.omni` — Villarreal-Cervantes et al.: the printed model M, C, G of (23), Ā (20),
  H, (26) (:mod:`.omni.model`), computed torque (33) and Table I (:mod:`.omni.control`),
  the reference (39)-(44) (:mod:`.omni.reference`), the Lyapunov analysis (36)-(38)
  (:mod:`.omni.stability`), its scenario, its case (:class:`~.omni.OmniCase`: runs,
  claims, Figs. 3-5), its figures and its MPC case.
* :mod:`.diff` — Pérez-Fuentevilla et al.: D (A.1), C (A.2), G (A.3), S (9), B (10), (11)
  (:mod:`.diff.model`), the leader-follower law (14)-(18), Tables 2-4 and the stability
  conditions (30)-(31) (:mod:`.diff.control`), the references (:mod:`.diff.reference`), its
  scenarios, its cases (:class:`~.diff.DiffCase`, one per path), its figures and MPC cases.

mmdyn's dynamics come from Pinocchio; a paper's printed model is a reference (``mmdyn
validate``) and a plant for the ``paper`` runs, never mmdyn's model.  The core names no
paper: the case registry loads :func:`cases` by module name (:data:`mmdyn.cases.registry.PROVIDERS`).
Light to import (no numpy): the subpackages load on first use.
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..cases.base import Case
    from ..robot import MobileManipulator
    from .diff.model import PaperDiffModel
    from .omni.model import PaperOmniModel

#: name → the module (relative) that defines it, imported on first access.
_EXPORTS = {"PaperDiffModel": ".diff.model", "PaperOmniModel": ".omni.model"}

__all__ = ["diff", "omni", "PaperDiffModel", "PaperOmniModel", "paper_model", "cases", "CITATIONS"]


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


#: The two papers, as their own texts name them (authors and title; the texts give no
#: venue, year or DOI): cited in the README, the docs' theory page (``docs/conf.py`` reads
#: them), ``CITATION.cff`` and the reproduction report.
CITATIONS = {
    "omni": (
        'M. G. Villarreal-Cervantes, C. A. Cruz-Villar, S. Saldívar, L. García: "Modelo dinámico '
        'acoplado y control de un manipulador paralelo móvil omnidireccional" (IPN)'
    ),
    "diff": (
        'J. G. Pérez-Fuentevilla, A. B. Morales-Díaz, A. Rodríguez-Ángeles: "Control de un robot '
        'manipulador móvil de dos grados de libertad" (CINVESTAV)'
    ),
}


def cases() -> list[Case]:
    """The papers' cases in the registry's order: omni, the diff paths, the two robustness
    studies, the three MPC cases (the provider :mod:`mmdyn.cases.registry` loads)."""
    from ..cases.robustness import RobustnessCase
    from .diff.case import DiffCase
    from .diff.mpc import DiffMPC
    from .omni.case import OmniCase
    from .omni.mpc import OmniMPC

    omni = OmniCase()
    diffs = [DiffCase(t) for t in DiffCase.TRAJECTORIES]
    return [
        omni,
        *diffs,
        RobustnessCase(omni, "omni: ±10 % model error, 3 N·m saturation, measurement noise", t_final=60.0),
        RobustnessCase(diffs[1], "diff (lemniscate): ±10 % model error, saturation, measurement noise"),
        OmniMPC("mpc-omni", "omni paper task, |u| ≤ 3 N·m: MPC vs computed torque (tuned, Table I)", omni),
        DiffMPC("mpc-diff-circle", "diff paper circle: MPC vs the paper's law (Table 2)", diffs[0]),
        DiffMPC("mpc-diff-lemniscate", "diff paper lemniscate: MPC vs the paper's law (Table 3)", diffs[1]),
    ]


def paper_model(robot: MobileManipulator, *, compiled: bool = False) -> PaperDiffModel | PaperOmniModel:
    """The printed model matching ``robot`` (diff or omni), in the robot's η coordinates.

    ``compiled=True``: the omni appendix's M, C, G from their compiled twin (the same numbers,
    ~10× faster: :class:`PaperOmniModel`); the diff appendix is cheap and has none.
    """
    from ..exceptions import MmdynError
    from .diff.model import PaperDiffModel
    from .omni.model import PaperOmniModel

    models: dict[str, type[PaperDiffModel] | type[PaperOmniModel]] = {"diff": PaperDiffModel, "omni": PaperOmniModel}
    model = models.get(str((robot.description.params or {}).get("robot")))
    if model is PaperOmniModel:
        return PaperOmniModel(robot, compiled=compiled)
    if model is PaperDiffModel:
        return PaperDiffModel(robot)
    raise MmdynError(
        f"no paper model for robot {robot.name!r}: the papers describe the built-in 'diff' and 'omni' robots"
    )
