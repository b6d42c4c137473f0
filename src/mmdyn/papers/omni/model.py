r"""The omni paper's closed-form model, **transcribed as printed** (reference only).

Villarreal-Cervantes, Cruz-Villar, Saldívar, García, "Modelo dinámico acoplado y control
de un manipulador paralelo móvil omnidireccional": the appendix's M, C, G of eq. (23),
Ā (20), H = Ā R̄⁻¹ J̄ R̄⁻¹ Āᵀ, the input map of (19)/(23) and the coupled world-frame model
(26).

Coordinates.  The appendix is written in ``q = [x_m, y_m, φ_m, q1, q2, q3]`` with
``q̇ = [η_m; ϑ̇]``: η_m is the mobile's **body-frame** twist (quasi-velocities, s1 = s2 = 0),
ϑ̇ the arm rates.  Eqs. (24)-(25) define η̇_m = O_wRᵀ η̇_w and take as the acceleration
``η̈_m = O_wRᵀ η̈_w + O_wṘᵀ η̇_w``: the time derivative of the body-frame components (not the
body-frame components of the world acceleration).  That is Pinocchio's convention for
its planar joint, so (23) compares with mmdyn's body-frame reduced model
(``base_velocity="body"``) term by term, and (26) with the world-frame one.

This module is quarantined from mmdyn's own dynamics.  Entries are as printed; where the
OCR garbled a symbol, the resolution is commented at the entry:

* ``l_1 m_x`` / ``l_1m_x`` (C_31, C_33, C_36) is the OCR of ``l_{m_x}`` (the arm mount's
  x offset): the same products appear as ``l_{m_x} m_i`` in M_23 and M_33, whose
  derivatives these are.  Read as ``l_mx``.
* C_43 and C_53: the last printed line of each comes after ``)\dot\phi_m``, a page-layout
  break; a C entry must be linear in the velocities, so those terms belong inside the
  bracket multiplying φ̇_m.
* M_15 and M_46 are printed without their symmetric partner; M_51 = M_15 and M_64 = M_46
  (M is symmetric).  M_52 (not printed) is taken equal to M_25 = 0.
* C_63 is neither printed nor listed among the zero entries; it is taken as 0 (as printed:
  absent).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ...exceptions import RobotMismatchError
from ...fast import OMNI_PAPER_SYMBOLS, omni_paper_twin

if TYPE_CHECKING:
    from ...robot import MobileManipulator

__all__ = [
    "OmniParams", "M", "C", "G", "A_bar", "R_bar", "H", "input_map", "coupled_world", "symbols", "PaperOmniModel",
]  # fmt: skip


@dataclass(frozen=True)
class OmniParams:
    """The paper's symbols (Table I), SI units.  Inertias: ``inertia[i]`` = the paper's I_i,
    (xx, yy, zz, xy, xz, yz)."""

    m: tuple[float, ...]  #: m_0 … m_5
    I0zz: float
    inertia: tuple[tuple[float, ...], ...]  #: the paper's I_1 … I_5 at [1] … [5] ([0] unused)
    l1: float
    l2: float
    l4: float
    lmx: float
    pcx: tuple[float, ...]  #: p_cix, index 1..5
    pcz: tuple[float, ...]  #: p_ciz, index 1..5
    L_bar: float
    r_bar: float
    J_bar: float
    directions: tuple[tuple[float, float], ...]  #: the first two rows of Ā, by column
    g: float

    @classmethod
    def from_params(cls, p: Mapping[str, Any]) -> OmniParams:
        """From an mmdyn parameter mapping (``urdf/omni.yaml``)."""
        ch, w, arm = p["chassis"], p["wheels"], p["arm"]
        links = [arm[f"link{i}"] for i in range(1, 6)]
        keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        return cls(
            m=(ch["mass"], *(lk["mass"] for lk in links)),
            I0zz=ch["izz"],
            inertia=((0.0,) * 6, *(tuple(lk[k] for k in keys) for lk in links)),
            l1=arm["l1"], l2=arm["l2"], l4=arm["l4"], lmx=arm["l_mx"],
            pcx=(0.0, *(lk["com_x"] for lk in links)),
            pcz=(0.0, *(lk["com_z"] for lk in links)),
            L_bar=w["lever"], r_bar=w["radius"], J_bar=w["spin_inertia"],
            directions=tuple(tuple(d) for d in w["directions"]),
            g=p["gravity"],
        )  # fmt: skip


def _zeros(xp: ModuleType) -> np.ndarray:
    """A 6×6 zero matrix: floats for numpy, objects (0) for sympy."""
    return np.zeros((6, 6)) if xp is np else np.full((6, 6), 0, dtype=object)


def _unpack(p: OmniParams) -> tuple[Any, ...]:
    m0, m1, m2, m3, m4, m5 = p.m
    Isym = {}  # keyed by the paper's symbols I1xx … I5yz
    for i in range(1, 6):
        for k, name in enumerate(("xx", "yy", "zz", "xy", "xz", "yz")):
            Isym[f"I{i}{name}"] = p.inertia[i][k]
    return m0, m1, m2, m3, m4, m5, Isym


def symbols(p: OmniParams) -> dict[str, float]:
    """The paper's symbols by name (m0 … m5, I0zz, I1xx … I5yz, l1, l2, l4, lmx, pc1x … pc5z, g),
    the values the printed functions use: what :func:`mmdyn.fast.omni_paper_twin` takes."""
    m0, m1, m2, m3, m4, m5, Isym = _unpack(p)
    out = dict(m0=m0, m1=m1, m2=m2, m3=m3, m4=m4, m5=m5, I0zz=p.I0zz, l1=p.l1, l2=p.l2, l4=p.l4, lmx=p.lmx, g=p.g)
    out.update(Isym)
    for i in range(1, 6):
        out[f"pc{i}x"], out[f"pc{i}z"] = p.pcx[i], p.pcz[i]
    return {name: out[name] for name in OMNI_PAPER_SYMBOLS}


def M(p: OmniParams, q: np.ndarray | Sequence[Any], xp: ModuleType = np) -> np.ndarray:
    """Inertia matrix of (23) (appendix), without H.  ``xp``: numpy, or sympy for symbols."""
    m0, m1, m2, m3, m4, m5, Isym = _unpack(p)
    l1, l2, l4, lmx = p.l1, p.l2, p.l4, p.lmx
    _, pc1x, pc2x, pc3x, pc4x, pc5x = p.pcx
    _, pc1z, pc2z, pc3z, pc4z, pc5z = p.pcz
    q1, q2, q3 = q[3], q[4], q[5]
    c, s = xp.cos, xp.sin
    ms = m0 + m1 + m2 + m3 + m4 + m5
    out = _zeros(xp)
    out[0, 0] = ms
    # M_12 = M_21 = M_24 = M_42 = M_25 = M_26 = M_62 = 0
    out[0, 2] = out[2, 0] = m1 * pc1z + m2 * pc2z + m3 * pc3z + m4 * pc4z + m5 * pc5z
    out[0, 3] = out[3, 0] = -s(q1) * (l1 * m4 + l1 * m5 + m1 * pc1x + m3 * pc3x)
    out[0, 4] = out[4, 0] = (
        l4 * m5 * s(q2) - l2 * m3 * s(q2) - m2 * pc2x * s(q2) + m4 * pc4x * s(q2) + m5 * pc5x * s(q2 + q3)
    )
    out[0, 5] = out[5, 0] = m5 * pc5x * s(q2 + q3)
    out[1, 1] = ms
    out[1, 2] = out[2, 1] = (
        lmx * m1 + lmx * m2 + lmx * m3 + lmx * m4 + lmx * m5
        - m5 * pc5x * c(q2 + q3) + l1 * m4 * c(q1) + l2 * m3 * c(q2) + l1 * m5 * c(q1)
        - l4 * m5 * c(q2) + m1 * pc1x * c(q1) + m2 * pc2x * c(q2) + m3 * pc3x * c(q1)
        - m4 * pc4x * c(q2)
    )  # fmt: skip
    out[2, 2] = (
        p.I0zz + Isym["I1xx"] + Isym["I2xx"] + Isym["I3xx"] + Isym["I4xx"] + Isym["I5xx"] / 2 + Isym["I5yy"] / 2
        + lmx**2 * m1 + lmx**2 * m2 + lmx**2 * m3 + lmx**2 * m4 + lmx**2 * m5
        + m1 * pc1z**2 + m2 * pc2z**2 + m3 * pc3z**2 + m4 * pc4z**2 + m5 * pc5x**2 / 2 + m5 * pc5z**2
        - Isym["I1xx"] * c(q1) ** 2 + Isym["I1yy"] * c(q1) ** 2
        - Isym["I2xx"] * c(q2) ** 2 + Isym["I2yy"] * c(q2) ** 2
        - Isym["I3xx"] * c(q1) ** 2 + Isym["I3yy"] * c(q1) ** 2
        - Isym["I4xx"] * c(q2) ** 2 + Isym["I4yy"] * c(q2) ** 2
        + Isym["I1xy"] * s(2 * q1) + Isym["I2xy"] * s(2 * q2) + Isym["I3xy"] * s(2 * q1) + Isym["I4xy"] * s(2 * q2)
        - Isym["I5xx"] * c(2 * q2 + 2 * q3) / 2 + Isym["I5yy"] * c(2 * q2 + 2 * q3) / 2
        + Isym["I5xy"] * s(2 * q2 + 2 * q3)
        + l1**2 * m4 * c(q1) ** 2 + l2**2 * m3 * c(q2) ** 2 + l1**2 * m5 * c(q1) ** 2 + l4**2 * m5 * c(q2) ** 2
        + m1 * pc1x**2 * c(q1) ** 2 + m2 * pc2x**2 * c(q2) ** 2 + m3 * pc3x**2 * c(q1) ** 2
        + m4 * pc4x**2 * c(q2) ** 2 + m5 * pc5x**2 * c(2 * q2 + 2 * q3) / 2
        - l1 * l4 * m5 * c(q1 + q2) + l2 * m3 * pc3x * c(q1 + q2)
        - l1 * m4 * pc4x * c(q1 + q2) - 2 * lmx * m5 * pc5x * c(q2 + q3)
        - l1 * m5 * pc5x * c(q1 - q2 - q3)
        + 2 * l1 * lmx * m4 * c(q1) + 2 * l2 * lmx * m3 * c(q2) + 2 * l1 * lmx * m5 * c(q1)
        - 2 * l4 * lmx * m5 * c(q2) + l4 * m5 * pc5x * c(q3) + 2 * lmx * m1 * pc1x * c(q1)
        + 2 * lmx * m2 * pc2x * c(q2) + 2 * lmx * m3 * pc3x * c(q1) - 2 * lmx * m4 * pc4x * c(q2)
        - l1 * m5 * pc5x * c(q1 + q2 + q3) - l1 * l4 * m5 * c(q1 - q2)
        + l2 * m3 * pc3x * c(q1 - q2) - l1 * m4 * pc4x * c(q1 - q2)
        + l4 * m5 * pc5x * c(2 * q2 + q3)
    )  # fmt: skip
    out[2, 3] = out[3, 2] = (
        Isym["I1yz"] * c(q1) + Isym["I3yz"] * c(q1) + Isym["I1xz"] * s(q1) + Isym["I3xz"] * s(q1)
        - l1 * m4 * pc4z * s(q1) - l1 * m5 * pc5z * s(q1) - m1 * pc1x * pc1z * s(q1)
        - m3 * pc3x * pc3z * s(q1)
    )  # fmt: skip
    out[2, 4] = out[4, 2] = -(
        Isym["I5yz"] * c(q2 + q3) + Isym["I5xz"] * s(q2 + q3) - Isym["I2yz"] * c(q2)
        + Isym["I4yz"] * c(q2) - Isym["I2xz"] * s(q2) + Isym["I4xz"] * s(q2) - m5 * pc5x * pc5z * s(q2 + q3)
        + l2 * m3 * pc3z * s(q2) - l4 * m5 * pc5z * s(q2) + m2 * pc2x * pc2z * s(q2)
        - m4 * pc4x * pc4z * s(q2)
    )  # fmt: skip
    out[2, 5] = out[5, 2] = -(Isym["I5yz"] * c(q2 + q3) + Isym["I5xz"] * s(q2 + q3) - m5 * pc5x * pc5z * s(q2 + q3))
    out[3, 3] = Isym["I1zz"] + Isym["I3zz"] + l1**2 * m4 + l1**2 * m5 + m1 * pc1x**2 + m3 * pc3x**2
    out[3, 4] = out[4, 3] = -(
        l1 * m5 * pc5x * c(q1 - q2 - q3) + l1 * l4 * m5 * c(q1 - q2)
        - l2 * m3 * pc3x * c(q1 - q2) + l1 * m4 * pc4x * c(q1 - q2)
    )  # fmt: skip
    out[3, 5] = out[5, 3] = -l1 * m5 * pc5x * c(q1 - q2 - q3)
    out[4, 4] = (
        m3 * l2**2 + m5 * l4**2 + 2 * m5 * c(q3) * l4 * pc5x + m2 * pc2x**2 + m4 * pc4x**2 + m5 * pc5x**2
        + Isym["I2zz"] + Isym["I4zz"] + Isym["I5zz"]
    )  # fmt: skip
    out[4, 5] = out[5, 4] = m5 * pc5x**2 + l4 * m5 * c(q3) * pc5x + Isym["I5zz"]
    out[5, 5] = m5 * pc5x**2 + Isym["I5zz"]
    return out


def G(p: OmniParams, q: np.ndarray | Sequence[Any], xp: ModuleType = np) -> np.ndarray:
    """Gravity vector of (23) (appendix)."""
    _, m1, m2, m3, m4, m5, _ = _unpack(p)
    l1, l2, l4, g = p.l1, p.l2, p.l4, p.g
    _, pc1x, pc2x, pc3x, pc4x, pc5x = p.pcx
    q1, q2, q3 = q[3], q[4], q[5]
    c = xp.cos
    return np.array(
        [
            0.0,
            0.0,
            0.0,
            g * (l1 * m4 * c(q1) + l1 * m5 * c(q1) + m1 * pc1x * c(q1) + m3 * pc3x * c(q1)),
            -g * (m5 * pc5x * c(q2 + q3) - l2 * m3 * c(q2) + l4 * m5 * c(q2) - m2 * pc2x * c(q2) + m4 * pc4x * c(q2)),
            -g * m5 * pc5x * c(q2 + q3),
        ]
    )


def C(p: OmniParams, q: np.ndarray | Sequence[Any], qd: np.ndarray | Sequence[Any], xp: ModuleType = np) -> np.ndarray:
    """Coriolis matrix of (23) (appendix); ``qd = [η_m (body twist), q̇1, q̇2, q̇3]``."""
    m0, m1, m2, m3, m4, m5, Isym = _unpack(p)
    l1, l2, l4, lmx = p.l1, p.l2, p.l4, p.lmx
    _, pc1x, pc2x, pc3x, pc4x, pc5x = p.pcx
    _, pc1z, pc2z, pc3z, pc4z, pc5z = p.pcz
    q1, q2, q3 = q[3], q[4], q[5]
    dphi, dq1, dq2, dq3 = qd[2], qd[3], qd[4], qd[5]
    c, s = xp.cos, xp.sin
    ms = m0 + m1 + m2 + m3 + m4 + m5
    out = _zeros(xp)
    # C_11 = C_13 = C_22 = C_25 = C_41 = C_44 = C_51 = C_61 = C_66 = 0
    out[0, 1] = -dphi * ms
    out[0, 3] = -c(q1) * (l1 * m4 + l1 * m5 + m1 * pc1x + m3 * pc3x) * dq1
    out[0, 4] = (
        m5 * pc5x * c(q2 + q3) - l2 * m3 * c(q2) + l4 * m5 * c(q2) - m2 * pc2x * c(q2) + m4 * pc4x * c(q2)
    ) * dq2
    out[0, 5] = m5 * pc5x * c(q2 + q3) * dq3 + 2 * m5 * pc5x * c(q2 + q3) * dq2
    out[1, 0] = dphi * ms
    out[1, 2] = dq2 * (
        l4 * m5 * s(q2) - l2 * m3 * s(q2) - m2 * pc2x * s(q2) + m4 * pc4x * s(q2) + m5 * pc5x * s(q2 + q3)
    )
    out[1, 3] = -dphi * s(q1) * (l1 * m4 + l1 * m5 + m1 * pc1x + m3 * pc3x)
    out[1, 5] = dphi * m5 * pc5x * s(q2 + q3)
    # C_31: "2 l_1 m_x m_i" read as 2 l_mx m_i (OCR of l_{m_x})
    out[2, 0] = dphi * (
        2 * lmx * m1 + 2 * lmx * m2 + 2 * lmx * m3 + 2 * lmx * m4 + 2 * lmx * m5
        - 2 * m5 * pc5x * c(q2 + q3) + 2 * l1 * m4 * c(q1)
        + 2 * l2 * m3 * c(q2) + 2 * l1 * m5 * c(q1) - 2 * l4 * m5 * c(q2)
        + 2 * m1 * pc1x * c(q1) + 2 * m2 * pc2x * c(q2) + 2 * m3 * pc3x * c(q1)
        - 2 * m4 * pc4x * c(q2)
    )  # fmt: skip
    out[2, 1] = -dphi * (2 * m1 * pc1z + 2 * m2 * pc2z + 2 * m3 * pc3z + 2 * m4 * pc4z + 2 * m5 * pc5z)
    # C_33: "2 l_1 m_x m_i" read as 2 l_mx m_i (OCR of l_{m_x})
    out[2, 2] = -(
        Isym["I2yy"] * s(2 * q2) - 2 * Isym["I4xy"] * c(2 * q2) - Isym["I2xx"] * s(2 * q2)
        - 2 * Isym["I2xy"] * c(2 * q2)
        - Isym["I4xx"] * s(2 * q2) + Isym["I4yy"] * s(2 * q2) - 2 * Isym["I5xy"] * c(2 * q2 + 2 * q3)
        - Isym["I5xx"] * s(2 * q2 + 2 * q3) + Isym["I5yy"] * s(2 * q2 + 2 * q3) + l2**2 * m3 * s(2 * q2)
        + l4**2 * m5 * s(2 * q2) + m2 * pc2x**2 * s(2 * q2) + m4 * pc4x**2 * s(2 * q2)
        + m5 * pc5x**2 * s(2 * q2 + 2 * q3) - l1 * l4 * m5 * s(q1 + q2)
        + l2 * m3 * pc3x * s(q1 + q2) - l1 * m4 * pc4x * s(q1 + q2)
        - 2 * lmx * m5 * pc5x * s(q2 + q3) + l1 * m5 * pc5x * s(q1 - q2 - q3)
        + 2 * l2 * lmx * m3 * s(q2) - 2 * l4 * lmx * m5 * s(q2) + 2 * lmx * m2 * pc2x * s(q2)
        - 2 * lmx * m4 * pc4x * s(q2) - l1 * m5 * pc5x * s(q1 + q2 + q3)
        + l1 * l4 * m5 * s(q1 - q2) - l2 * m3 * pc3x * s(q1 - q2)
        + l1 * m4 * pc4x * s(q1 - q2) + 2 * l4 * m5 * pc5x * s(2 * q2 + q3)
    ) * dq2 - (
        2 * Isym["I1xy"] + 2 * Isym["I3xy"] - 4 * Isym["I1xy"] * c(q1) ** 2 - 4 * Isym["I3xy"] * c(q1) ** 2
        - Isym["I1xx"] * s(2 * q1) + Isym["I1yy"] * s(2 * q1) - Isym["I3xx"] * s(2 * q1) + Isym["I3yy"] * s(2 * q1)
        + l1**2 * m4 * s(2 * q1) + l1**2 * m5 * s(2 * q1) + m1 * pc1x**2 * s(2 * q1) + m3 * pc3x**2 * s(2 * q1)
        + 2 * l1 * lmx * m4 * s(q1) + 2 * l1 * lmx * m5 * s(q1) + 2 * lmx * m1 * pc1x * s(q1)
        + 2 * lmx * m3 * pc3x * s(q1) - 2 * l1 * l4 * m5 * c(q2) * s(q1)
        + 2 * l2 * m3 * pc3x * c(q2) * s(q1) - 2 * l1 * m4 * pc4x * c(q2) * s(q1)
        + 2 * l1 * m5 * pc5x * s(q1) * s(q2) * s(q3)
        - 2 * l1 * m5 * pc5x * c(q2) * c(q3) * s(q1)
    ) * dq1  # fmt: skip
    out[2, 3] = (
        Isym["I1xz"] * c(q1) + Isym["I3xz"] * c(q1) - Isym["I1yz"] * s(q1) - Isym["I3yz"] * s(q1)
        - l1 * m4 * pc4z * c(q1) - l1 * m5 * pc5z * c(q1) - m1 * pc1x * pc1z * c(q1)
        - m3 * pc3x * pc3z * c(q1)
    ) * dq1  # fmt: skip
    out[2, 4] = (
        Isym["I5yz"] * s(q2 + q3) - Isym["I5xz"] * c(q2 + q3) + Isym["I2xz"] * c(q2)
        - Isym["I4xz"] * c(q2) - Isym["I2yz"] * s(q2) + Isym["I4yz"] * s(q2) + m5 * pc5x * pc5z * c(q2 + q3)
        - l2 * m3 * pc3z * c(q2) + l4 * m5 * pc5z * c(q2) - m2 * pc2x * pc2z * c(q2)
        + m4 * pc4x * pc4z * c(q2)
    ) * dq2  # fmt: skip
    # C_36: "2 l_1 m_x m_5" read as 2 l_mx m_5 (OCR of l_{m_x})
    out[2, 5] = (
        (Isym["I5yz"] * s(q2 + q3) - Isym["I5xz"] * c(q2 + q3) + m5 * pc5x * pc5z * c(q2 + q3)) * dq3
        + (2 * Isym["I5yz"] * s(q2 + q3) - 2 * Isym["I5xz"] * c(q2 + q3) + 2 * m5 * pc5x * pc5z * c(q2 + q3)) * dq2
        - dphi * (
            Isym["I5yy"] * s(2 * q2 + 2 * q3) - Isym["I5xx"] * s(2 * q2 + 2 * q3)
            - 2 * Isym["I5xy"] * c(2 * q2 + 2 * q3)
            + m5 * pc5x**2 * s(2 * q2 + 2 * q3) - 2 * lmx * m5 * pc5x * s(q2 + q3)
            + l1 * m5 * pc5x * s(q1 - q2 - q3) + l4 * m5 * pc5x * s(q3)
            - l1 * m5 * pc5x * s(q1 + q2 + q3) + l4 * m5 * pc5x * s(2 * q2 + q3)
        )
    )  # fmt: skip
    out[3, 1] = (2 * l1 * m4 * s(q1) + 2 * l1 * m5 * s(q1) + 2 * m1 * pc1x * s(q1) + 2 * m3 * pc3x * s(q1)) * dphi
    # C_43: its last printed line (after ")φ̇_m") belongs inside the bracket (OCR layout)
    out[3, 2] = (
        Isym["I1yy"] * s(2 * q1) / 2 - Isym["I3xy"] * c(2 * q1) - Isym["I1xx"] * s(2 * q1) / 2
        - Isym["I1xy"] * c(2 * q1) - Isym["I3xx"] * s(2 * q1) / 2 + Isym["I3yy"] * s(2 * q1) / 2
        + l1**2 * m4 * s(2 * q1) / 2 + l1**2 * m5 * s(2 * q1) / 2 + m1 * pc1x**2 * s(2 * q1) / 2
        + m3 * pc3x**2 * s(2 * q1) / 2 - l1 * l4 * m5 * s(q1 + q2) / 2
        + l2 * m3 * pc3x * s(q1 + q2) / 2 - l1 * m4 * pc4x * s(q1 + q2) / 2
        - l1 * m5 * pc5x * s(q1 - q2 - q3) / 2 + l1 * lmx * m4 * s(q1) + l1 * lmx * m5 * s(q1)
        + lmx * m1 * pc1x * s(q1) + lmx * m3 * pc3x * s(q1)
        - l1 * m5 * pc5x * s(q1 + q2 + q3) / 2 - l1 * l4 * m5 * s(q1 - q2) / 2
        + l2 * m3 * pc3x * s(q1 - q2) / 2 - l1 * m4 * pc4x * s(q1 - q2) / 2
    ) * dphi  # fmt: skip
    out[3, 4] = (
        l2 * m3 * pc3x * s(q1 - q2) - l1 * l4 * m5 * s(q1 - q2)
        - l1 * m5 * pc5x * s(q1 - q2 - q3) - l1 * m4 * pc4x * s(q1 - q2)
    ) * dq2  # fmt: skip
    out[3, 5] = -l1 * m5 * pc5x * s(q1 - q2 - q3) * dq3 - 2 * l1 * m5 * pc5x * s(q1 - q2 - q3) * dq2
    out[4, 1] = -(
        2 * l4 * m5 * s(q2) - 2 * l2 * m3 * s(q2) - 2 * m2 * pc2x * s(q2)
        + 2 * m4 * pc4x * s(q2) + 2 * m5 * pc5x * s(q2 + q3)
    ) * dphi  # fmt: skip
    # C_53: its last printed line (after ")φ̇_m") belongs inside the bracket (OCR layout)
    out[4, 2] = (
        Isym["I2yy"] * s(2 * q2) / 2 - Isym["I4xy"] * c(2 * q2) - Isym["I2xx"] * s(2 * q2) / 2
        - Isym["I2xy"] * c(2 * q2) - Isym["I4xx"] * s(2 * q2) / 2 + Isym["I4yy"] * s(2 * q2) / 2
        - Isym["I5xy"] * c(2 * q2 + 2 * q3) - Isym["I5xx"] * s(2 * q2 + 2 * q3) / 2
        + Isym["I5yy"] * s(2 * q2 + 2 * q3) / 2 + l2**2 * m3 * s(2 * q2) / 2 + l4**2 * m5 * s(2 * q2) / 2
        + m2 * pc2x**2 * s(2 * q2) / 2 + m4 * pc4x**2 * s(2 * q2) / 2
        + m5 * pc5x**2 * s(2 * q2 + 2 * q3) / 2 - l1 * l4 * m5 * s(q1 + q2) / 2
        + l2 * m3 * pc3x * s(q1 + q2) / 2 - l1 * m4 * pc4x * s(q1 + q2) / 2
        - lmx * m5 * pc5x * s(q2 + q3) + l1 * m5 * pc5x * s(q1 - q2 - q3) / 2
        + l2 * lmx * m3 * s(q2) - l4 * lmx * m5 * s(q2) + lmx * m2 * pc2x * s(q2)
        - lmx * m4 * pc4x * s(q2) - l1 * m5 * pc5x * s(q1 + q2 + q3) / 2
        + l1 * l4 * m5 * s(q1 - q2) / 2 - l2 * m3 * pc3x * s(q1 - q2) / 2
        + l1 * m4 * pc4x * s(q1 - q2) / 2 + l4 * m5 * pc5x * s(2 * q2 + q3)
    ) * dphi  # fmt: skip
    out[4, 3] = (
        l1 * m5 * pc5x * s(q1 - q2 - q3) + l1 * l4 * m5 * s(q1 - q2)
        - l2 * m3 * pc3x * s(q1 - q2) + l1 * m4 * pc4x * s(q1 - q2)
    ) * dq1  # fmt: skip
    out[4, 4] = -2 * l4 * m5 * pc5x * s(q3) * dq3
    out[4, 5] = -l4 * m5 * pc5x * s(q3) * dq3
    out[5, 1] = -2 * m5 * pc5x * s(q2 + q3) * dphi
    # C_63: not printed (and not among the listed zeros): absent, i.e. 0 as printed
    out[5, 3] = l1 * m5 * pc5x * s(q1 - q2 - q3) * dq1
    out[5, 4] = l4 * m5 * pc5x * s(q3) * dq2
    return out


def A_bar(p: OmniParams) -> np.ndarray:
    """Ā of (20): columns [d_i; L̄] (the paper prints the directions of Fig. 2 and L̄_i = L̄)."""
    d = np.array(p.directions, dtype=float)
    return np.vstack([d[:, 0], d[:, 1], np.full(len(d), p.L_bar)])


def R_bar(p: OmniParams) -> np.ndarray:
    """R̄ = r̄ I."""
    return p.r_bar * np.eye(3)


def H(p: OmniParams) -> np.ndarray:
    """Wheel-inertia coupling H = Ā R̄⁻¹ J̄ R̄⁻¹ Āᵀ (after eq. 26)."""
    A, Rinv = A_bar(p), np.linalg.inv(R_bar(p))
    return A @ Rinv @ (p.J_bar * np.eye(3)) @ Rinv @ A.T


def input_map(p: OmniParams) -> np.ndarray:
    """[[Ā R̄⁻¹, 0], [0, I]]: (23)/(26) right-hand side for u = [τ̄ (wheels); τ (arm)]."""
    out = np.zeros((6, 6))
    out[:3, :3] = A_bar(p) @ np.linalg.inv(R_bar(p))
    out[3:, 3:] = np.eye(3)
    return out


def _rot_T(phi: float, dphi: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """O_wRᵀ (3×3 about z) and its time derivative O_wṘᵀ."""
    c, s = np.cos(phi), np.sin(phi)
    RT = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    RTdot = dphi * np.array([[-s, c, 0.0], [-c, -s, 0.0], [0.0, 0.0, 0.0]])
    return RT, RTdot


def coupled_world(
    p: OmniParams, q: np.ndarray, qdot_w: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The coupled model (26) at ``q = [x, y, φ, q1, q2, q3]``, ``q̇_w = [ẋ, ẏ, φ̇, q̇1, q̇2, q̇3]``.

    Returns ``(A26, b26, G, U)`` with ``A26 [η̈_w; ϑ̈] + b26 + G = U u``; ``b26`` is the
    velocity term of (26), C(q, q̇) evaluated at the body twist η_m = O_wRᵀ η̇_w (24).
    A26 is not symmetric: (26) is (23) with (24)-(25) substituted, rows still in the body
    frame.
    """
    qdot_w = np.asarray(qdot_w, dtype=float)
    RT, RTdot = _rot_T(q[2], qdot_w[2])
    eta_m = np.concatenate([RT @ qdot_w[:3], qdot_w[3:]])
    Mq, Cq, Hm = M(p, q), C(p, q, eta_m), H(p)
    Ma, Mb, Mc, Md = Mq[:3, :3], Mq[:3, 3:], Mq[3:, :3], Mq[3:, 3:]
    Ca, Cb, Cc, Cd = Cq[:3, :3], Cq[:3, 3:], Cq[3:, :3], Cq[3:, 3:]
    A26 = np.block([[(Ma + Hm) @ RT, Mb], [Mc @ RT, Md]])
    V26 = np.block([[Ca @ RT + (Ma + Hm) @ RTdot, Cb], [Cc @ RT + Mc @ RTdot, Cd]])
    return A26, V26 @ qdot_w, G(p, q), input_map(p)


@dataclass(frozen=True)
class PaperReduced:
    """The paper's model in mmdyn's reduced form ``D η̇ + h = P τ`` (rows premultiplied
    by blockdiag(O_wR, I) in world coordinates, so that D is the symmetric inertia)."""

    D: np.ndarray
    Ceta: np.ndarray
    G: np.ndarray
    P: np.ndarray

    @property
    def h(self) -> np.ndarray:
        """C̄η + Ḡ: the velocity and gravity terms together."""
        return self.Ceta + self.G


class PaperOmniModel:
    """The paper's printed model where mmdyn expects a robot's reduced model.

    World-frame robots (η = [ẋ, ẏ, φ̇, q̇1, q̇2, q̇3]) use (26); body-frame robots
    (``base_velocity="body"``) use (23) with H.  τ = [τ_4, τ_5, τ_6, τ_1, τ_2, τ_3].

    ``compiled=True``: the entries of M, C, G come from their compiled twin
    (:func:`mmdyn.fast.omni_paper_twin`, the same printed formulas, bit-identical — tested),
    the algebra of (23)/(26) from the same numpy operations as :func:`coupled_world` with
    H and the input map computed once: the same numbers, ~20× faster, for the paper's model as
    a simulation plant.  Without numba it stays the printed module (``self.compiled`` is False).
    """

    def __init__(self, robot: MobileManipulator, params: OmniParams | None = None, *, compiled: bool = False) -> None:
        if robot.base_kind != "omni" or robot.n_eta != 6:
            raise RobotMismatchError(
                "PaperOmniModel needs the omni robot (omni base, 3 arm joints): pass mmdyn.load('omni')"
            )
        self.robot = robot
        self.params = params or OmniParams.from_params(robot.description.params)
        self.frame = robot.base_map.frame
        self._twin = omni_paper_twin(symbols(self.params)) if compiled else None
        if self._twin is not None:  # parameter-only terms, once (deterministic: the same bits every call)
            self._H, self._U = H(self.params), input_map(self.params)

    @property
    def compiled(self) -> bool:
        """Whether M, C, G come from the compiled twin (else from the printed functions)."""
        return self._twin is not None

    def reduced(self, q: np.ndarray, eta: ArrayLike, *, coriolis_matrix: bool = False) -> PaperReduced:
        """The paper's reduced terms at mmdyn's Pinocchio ``q`` and η (``coriolis_matrix`` is ignored)."""
        p = self.params
        qm = self.robot.coordinates(q)
        eta = np.asarray(eta, dtype=float)
        if self._twin is not None:
            return self._reduced_compiled(qm, eta)
        if self.frame == "body":
            Mq = M(p, qm)
            Mq[:3, :3] += H(p)
            return PaperReduced(D=Mq, Ceta=C(p, qm, eta) @ eta, G=G(p, qm), P=input_map(p))
        A26, b26, G26, U = coupled_world(p, qm, eta)
        W = np.eye(6)
        W[:3, :3] = _rot_T(qm[2])[0].T  # O_wR
        return PaperReduced(D=W @ A26, Ceta=W @ b26, G=W @ G26, P=W @ U)

    def _reduced_compiled(self, qm: np.ndarray, eta: np.ndarray) -> PaperReduced:
        """:meth:`reduced` with the twin's M, C, G: operation for operation the printed path
        (:func:`coupled_world`'s blocks, products and sums, in its order), so the same bits."""
        assert self._twin is not None
        if self.frame == "body":
            Mq, Cq, Gq = self._twin.terms(qm, eta)
            Mq[:3, :3] += self._H
            return PaperReduced(D=Mq, Ceta=Cq @ eta, G=Gq, P=self._U.copy())
        RT, RTdot = _rot_T(qm[2], eta[2])
        eta_m = np.concatenate([RT @ eta[:3], eta[3:]])
        Mq, Cq, G26 = self._twin.terms(qm, eta_m)
        Hm = self._H
        Ma, Mb, Mc, Md = Mq[:3, :3], Mq[:3, 3:], Mq[3:, :3], Mq[3:, 3:]
        Ca, Cb, Cc, Cd = Cq[:3, :3], Cq[:3, 3:], Cq[3:, :3], Cq[3:, 3:]
        A26, V26 = np.empty((6, 6)), np.empty((6, 6))  # np.block of coupled_world, filled in place
        A26[:3, :3], A26[:3, 3:], A26[3:, :3], A26[3:, 3:] = (Ma + Hm) @ RT, Mb, Mc @ RT, Md
        V26[:3, :3], V26[:3, 3:] = Ca @ RT + (Ma + Hm) @ RTdot, Cb
        V26[3:, :3], V26[3:, 3:] = Cc @ RT + Mc @ RTdot, Cd
        b26 = V26 @ eta
        W = np.eye(6)
        W[:3, :3] = RT.T  # O_wR
        return PaperReduced(D=W @ A26, Ceta=W @ b26, G=W @ G26, P=W @ self._U)

    def eta_dot(self, q: np.ndarray, eta: ArrayLike, tau: ArrayLike) -> np.ndarray:
        """η̇ = D̄⁻¹(P τ - C̄η - Ḡ) of the paper's model."""
        t = self.reduced(q, eta)
        return np.linalg.solve(t.D, t.P @ np.asarray(tau, dtype=float) - t.h)

    def v(self, q: np.ndarray, eta: ArrayLike) -> np.ndarray:
        """Kinematics are mmdyn's (wheel rates follow (21))."""
        return self.robot.v(q, eta)
