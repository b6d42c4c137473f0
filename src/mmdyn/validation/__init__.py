"""Validation: the papers' printed models against mmdyn's Pinocchio model (and MuJoCo).

* :mod:`.sampling` — seeded random physically valid parameters.
* :mod:`.reference` — velocity terms from a mass matrix alone (no Pinocchio).
* :mod:`.compare` — entry-by-entry comparison over samples, with verdicts.
* :mod:`.symbolic` — exact sympy derivations for the diagnoses.
* :mod:`.diagnoses` — the diagnosis of every known disagreement.
* :mod:`.engines` — MuJoCo's mass matrix and bias forces against Pinocchio's.
* :mod:`.report` — the Markdown/JSON report; :mod:`.cli` — ``mmdyn validate``.
"""

from .._lazy import lazy_exports

lazy_exports(__name__, {
    ".compare": ("mismatches", "summarize", "validate_diff", "validate_omni"),
    ".diagnoses": ("DIAGNOSES", "Diagnosis"),
    ".report": ("run_validation", "write_report"),
})  # fmt: skip

__all__ = [
    "DIAGNOSES",
    "Diagnosis",
    "mismatches",
    "run_validation",
    "summarize",
    "validate_diff",
    "validate_omni",
    "write_report",
]
