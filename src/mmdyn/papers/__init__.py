"""The papers' closed-form models, transcribed as printed: a reference, not mmdyn's dynamics.

mmdyn's dynamics come from Pinocchio (:mod:`mmdyn.dynamics`, :mod:`mmdyn.reduction`).
This package holds the two papers' appendices exactly as printed (with OCR resolutions
commented in place), for validation (``mmdyn validate``) and to run a paper's own
equations as a simulation plant.  Nothing in mmdyn's library layers imports it.

* :mod:`.diff`: Pérez-Fuentevilla et al., D (A.1), C (A.2), G (A.3), S (9), B (10), (11).
* :mod:`.omni`: Villarreal-Cervantes et al., M, C, G of (23), Ā (20), H, (26).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from . import diff, omni
from .diff import PaperDiffModel
from .omni import PaperOmniModel

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["diff", "omni", "PaperDiffModel", "PaperOmniModel", "paper_model", "CITATIONS"]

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


#: built-in robot name → its paper's printed model
_MODELS = {"diff": PaperDiffModel, "omni": PaperOmniModel}


def paper_model(robot: MobileManipulator, *, compiled: bool = False) -> PaperDiffModel | PaperOmniModel:
    """The printed model matching ``robot`` (diff or omni), in the robot's η coordinates.

    ``compiled=True``: the omni appendix's M, C, G from their compiled twin (the same numbers,
    ~10× faster: :class:`PaperOmniModel`); the diff appendix is cheap and has none.
    """
    from ..exceptions import MmdynError

    params = robot.description.params
    name = (params or {}).get("robot")
    model = _MODELS.get(name)
    if model is PaperOmniModel:
        return PaperOmniModel(robot, compiled=compiled)
    if model is not None:
        return model(robot)
    raise MmdynError(
        f"no paper model for robot {robot.name!r}: the papers describe the built-in 'diff' and 'omni' robots"
    )
