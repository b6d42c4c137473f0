"""Diagnoses of every disagreement between the papers' appendices and mmdyn.

Each key names a compared item exactly as :mod:`.compare` reports it:
``(robot, quantity, row, term)``, with 1-based rows and terms named by velocity
products (``"w^2"``, ``"vy*w"``; omni velocities ``vx, vy, w`` are the body twist η_m and
``dq1 … dq3`` the arm rates).  The tests require the set of mismatches found over random
parameters and states to equal the set of keys here, and each diagnosis is backed by the
exact sympy derivation in :mod:`.symbolic` (no Pinocchio): the printed coefficient, the
coefficient derived from the paper's own inertia matrix, and their difference.

Notation in the texts: X = M_23 = Σ m_i x_i (the arm's first mass moment along the
mobile's x axis, l_mx terms included), Y = M_13 = Σ m_i p_ciz, and M_1j = ∂X/∂q_j
(j = q1, q2, q3) — all entries of the paper's own M, which agree with Pinocchio.

Classification.  None of these is an OCR artefact: the factors are printed explicitly and
consistently (a 2 inside C_31, C_32, C_42, C_52, C_62; C_13 is listed among the zeros),
and none is a convention difference: the paper's M agrees with mmdyn's body-frame model
entry for entry, which fixes the velocity convention to that of (24)-(25) (acceleration =
time derivative of the body-frame components), and the alternative reading (body-frame
components of the world acceleration) disagrees in more terms (the report counts them).
They are errors of the paper's appendix in the quasi-velocity (ω × momentum) terms that
couple the base and the arm; C_63 is the exception, an entry absent from the print.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Diagnosis", "DIAGNOSES"]


@dataclass(frozen=True)
class Diagnosis:
    """Why a printed entry of a paper differs from mmdyn's: the kind, the entries, the explanation."""

    kind: str  #: "paper error", "omission", "OCR artefact" or "convention"
    entries: str  #: the printed entries responsible
    text: str  #: what is wrong and what agrees


_ROW2_CORIOLIS = (
    "The Coriolis force 2 φ̇ Σ m_i ẋ_i of the y_m equation has half its value: the printed "
    "C_24 = -φ̇ sin q1 (…) = φ̇ M_14, C_26 = φ̇ m_5 p_c5x sin(q2+q3) = φ̇ M_16 and the q̇2 "
    "part of C_23 (= q̇2 M_15) carry a factor 1 where Euler–Poincaré gives 2 (φ̇ p_x contributes "
    "one, Ṁ_23 φ̇ the other)."
)
_ARM_VY_W = (
    "A factor 2 too many: the printed C_{j2} = -2 (∂X/∂q_j) φ̇ (C_42, C_52, C_62) gives the "
    "v_y φ̇ term of the arm equations twice; ½ η ᵀ ∂M/∂q_j η gives -(∂X/∂q_j) v_y φ̇ once."
)

DIAGNOSES: dict[tuple[str, str, int, str], Diagnosis] = {
    ("omni", "Cqd", 1, "w^2"): Diagnosis(
        "paper error",
        "C_13",
        "The centripetal force -φ̇² X on the base (the arm's CoM ahead of the base centre) is "
        "missing: C_13 is listed as 0; with C_13 = -X φ̇ the row agrees.",
    ),
    ("omni", "Cqd", 2, "w^2"): Diagnosis(
        "paper error",
        "C_23",
        "The centripetal force Y φ̇² (the arm CoMs' lateral offsets p_ciz) is missing: C_23 is "
        "printed with q̇2 terms only; it needs + Y φ̇.",
    ),
    ("omni", "Cqd", 2, "w*dq1"): Diagnosis("paper error", "C_24", _ROW2_CORIOLIS),
    ("omni", "Cqd", 2, "w*dq2"): Diagnosis("paper error", "C_23", _ROW2_CORIOLIS),
    ("omni", "Cqd", 2, "w*dq3"): Diagnosis("paper error", "C_26", _ROW2_CORIOLIS),
    ("omni", "Cqd", 3, "vx*w"): Diagnosis(
        "paper error",
        "C_31",
        "C_31 = 2 X φ̇ is twice the Euler–Poincaré value X φ̇ (v_x p_y contributes X v_x φ̇ once). "
        "Together with C_13 = 0 this also breaks Ṁ = C + Cᵀ: C_13 + C_31 = 2 X φ̇ but Ṁ_13 = 0.",
    ),
    ("omni", "Cqd", 3, "vy*w"): Diagnosis(
        "paper error",
        "C_32",
        "C_32 = -2 Y φ̇ is twice the Euler–Poincaré value -Y φ̇ (-v_y p_x contributes once).",
    ),
    ("omni", "Cqd", 4, "vy*w"): Diagnosis("paper error", "C_42", _ARM_VY_W),
    ("omni", "Cqd", 5, "vy*w"): Diagnosis("paper error", "C_52", _ARM_VY_W),
    ("omni", "Cqd", 6, "vy*w"): Diagnosis("paper error", "C_62", _ARM_VY_W),
    ("omni", "Cqd", 6, "w^2"): Diagnosis(
        "omission",
        "C_63",
        "C_63 is neither printed nor listed among the zero entries (lost in typesetting or "
        "OCR, which cannot be told apart here).  Its φ̇² term, -½ (∂M_33/∂q3) φ̇², is the "
        "centripetal torque on the q3 joint; with C_63 = -½ (∂M_33/∂q3) φ̇ the row agrees.",
    ),
}
