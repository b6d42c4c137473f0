r"""The diff paper's closed-form model, **transcribed as printed** (reference only).

Pérez-Fuentevilla, Morales-Díaz, Rodríguez-Ángeles, "Control de un robot manipulador
móvil de dos grados de libertad": Appendix A (D (A.1), C (A.2), G (A.3)), S(q) (9),
B(q) (10), A(q) (8) and the reduced model (11).  Coordinates are the paper's
``q = [x, y, θ, φ1, φ2]`` (world frame), ``q̇`` their rates.

This module is quarantined from mmdyn's own dynamics (which come from Pinocchio); it is
used to validate them (``mmdyn validate``) and to run the paper's own equations as a
plant.  Entries are as printed, typos included: a disagreement with Pinocchio is a
finding for the validation report, never something to fix here.  OCR resolutions:

* The C entries are split across the page: C_23 … C_45 are printed under (A.1), C_53 and
  C_54 after (A.3).  All are collected in :func:`C`.
* (A.2) lists the zero entries C_11 = C_12 = C_21 = C_22 = C_31 = C_32 = 0 and
  C_41 = C_42 = C_51 = C_52 = C_55 = 0.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ...exceptions import RobotMismatchError

if TYPE_CHECKING:
    from ...robot import MobileManipulator

__all__ = ["DiffParams", "D", "C", "G", "S", "Sdot", "B", "A", "reduced", "PaperDiffModel"]


@dataclass(frozen=True)
class DiffParams:
    """The paper's symbols (Table 1), SI units."""

    m1: float
    m2: float
    m3: float
    I1zz: float
    I2xx: float
    I2yy: float
    I2zz: float
    I3xx: float
    I3yy: float
    I3zz: float
    px: float
    py: float
    Lx: float
    Ly: float
    L1: float
    L2: float
    Lc1: float
    Lc2: float
    R: float
    L: float
    h: float
    g: float

    @classmethod
    def from_params(cls, p: Mapping[str, Any]) -> DiffParams:
        """From an mmdyn parameter mapping (``urdf/diff.yaml``)."""
        ch, w, arm = p["chassis"], p["wheels"], p["arm"]
        l1, l2 = arm["link1"], arm["link2"]
        return cls(
            m1=ch["mass"], m2=l1["mass"], m3=l2["mass"],
            I1zz=ch["izz"], I2xx=l1["ixx"], I2yy=l1["iyy"], I2zz=l1["izz"],
            I3xx=l2["ixx"], I3yy=l2["iyy"], I3zz=l2["izz"],
            px=ch["p_x"], py=ch["p_y"], Lx=arm["L_x"], Ly=arm["L_y"],
            L1=l1["length"], L2=l2["length"], Lc1=l1["com"], Lc2=l2["com"],
            R=w["radius"], L=w["half_track"], h=ch["height"], g=p["gravity"],
        )  # fmt: skip


def _zeros(xp: ModuleType) -> np.ndarray:
    """A 5×5 zero matrix: floats for numpy, objects (0) for sympy."""
    return np.zeros((5, 5)) if xp is np else np.full((5, 5), 0, dtype=object)


def D(p: DiffParams, q: np.ndarray | Sequence[Any], xp: ModuleType = np) -> np.ndarray:
    """Inertia matrix (A.1).  ``xp``: numpy, or sympy for symbols."""
    _, _, th, f1, f2 = q
    m1, m2, m3 = p.m1, p.m2, p.m3
    Lx, Ly, L1, Lc1, Lc2 = p.Lx, p.Ly, p.L1, p.Lc1, p.Lc2
    ct, st = xp.cos(th), xp.sin(th)
    c1, s1 = xp.cos(f1), xp.sin(f1)
    c2 = xp.cos(f2)
    c12, s12 = xp.cos(f1 + f2), xp.sin(f1 + f2)
    d = _zeros(xp)
    d[0, 0] = d[1, 1] = m1 + m2 + m3
    d[0, 1] = d[1, 0] = 0.0
    d[0, 2] = d[2, 0] = (
        (m1 * p.px - Lx * (m2 + m3)) * ct
        - (m1 * p.py + Ly * (m2 + m3)) * st
        - (m2 * Lc1 + m3 * L1) * c1 * st
        - m3 * Lc2 * st * c12
    )
    d[0, 3] = d[3, 0] = -m3 * Lc2 * s12 * ct - (m2 * Lc1 + m3 * L1) * ct * s1
    d[0, 4] = d[4, 0] = -m3 * Lc2 * s12 * ct
    d[1, 2] = d[2, 1] = (
        (m1 * p.py + Ly * (m2 + m3)) * ct
        + (m1 * p.px - Lx * (m2 + m3)) * st
        + (m2 * Lc1 + m3 * L1) * c1 * ct
        + m3 * Lc2 * c12 * ct
    )
    d[1, 3] = d[3, 1] = -m3 * Lc2 * s12 * st - (m2 * Lc1 + m3 * L1) * s1 * st
    d[1, 4] = d[4, 1] = -m3 * Lc2 * s12 * st
    d[2, 2] = (
        p.I1zz
        + p.I2xx * s1**2
        + p.I3xx * s12**2
        + p.I2yy * c1**2
        + p.I3yy * c12**2
        + (m2 + m3) * (Lx**2 + Ly**2)
        + m2 * Lc1**2 * c1**2
        + m3 * Lc2**2 * c12**2
        + m1 * (p.px**2 + p.py**2)
        + 2 * Ly * (m2 * Lc1 + m3 * L1) * c1
        + 2 * m3 * Lc2 * Ly * c12
        + m3 * L1 * Lc2 * c2
        + m3 * L1 * Lc2 * xp.cos(2 * f1 + f2)
        + m3 * L1**2 * c1**2
    )
    d[2, 3] = d[3, 2] = Lx * m3 * Lc2 * s12 + Lx * (m2 * Lc1 + m3 * L1) * s1
    d[2, 4] = d[4, 2] = m3 * Lc2 * Lx * s12
    d[3, 3] = m3 * L1**2 + 2 * m3 * L1 * Lc2 * c2 + m2 * Lc1**2 + m3 * Lc2**2 + p.I2zz + p.I3zz
    d[3, 4] = d[4, 3] = m3 * (Lc2**2 + L1 * Lc2 * c2) + p.I3zz
    d[4, 4] = m3 * Lc2**2 + p.I3zz
    return d


def C(p: DiffParams, q: np.ndarray | Sequence[Any], qd: np.ndarray | Sequence[Any], xp: ModuleType = np) -> np.ndarray:
    """Coriolis matrix (A.2), entries C_23 … C_45 and C_53, C_54 as printed elsewhere."""
    _, _, th, f1, f2 = q
    _, _, dth, df1, df2 = qd
    m1, m2, m3 = p.m1, p.m2, p.m3
    Lx, Ly, L1, Lc1, Lc2 = p.Lx, p.Ly, p.L1, p.Lc1, p.Lc2
    I2xx, I2yy, I3xx, I3yy = p.I2xx, p.I2yy, p.I3xx, p.I3yy
    ct, st = xp.cos(th), xp.sin(th)
    c1, s1 = xp.cos(f1), xp.sin(f1)
    s2 = xp.sin(f2)
    c12, s12 = xp.cos(f1 + f2), xp.sin(f1 + f2)
    s2f1f2 = xp.sin(2 * f1 + f2)
    s2f12 = xp.sin(2 * f1 + 2 * f2)
    a = m2 * Lc1 + m3 * L1
    c = _zeros(xp)
    c[0, 2] = (
        dth * (-m1 * p.px + (m2 + m3) * Lx) * st
        - dth * (m1 * p.py + (m2 + m3) * Ly) * ct
        - Lc2 * m3 * dth * c12 * ct
        + m3 * Lc2 * (df1 + df2) * s12 * st
        + a * (df1 * s1 * st - dth * c1 * ct)
    )
    c[0, 3] = (
        dth * m3 * Lc2 * s12 * st
        + dth * a * s1 * st
        - df1 * m3 * Lc2 * c12 * ct
        - df1 * (m3 * L1 + m2 * Lc1) * c1 * ct
        - m3 * Lc2 * df2 * c12 * ct
    )
    c[0, 4] = dth * m3 * Lc2 * s12 * st - m3 * Lc2 * (df1 + df2) * c12 * ct
    c[1, 2] = (
        dth * (m1 * p.px - (m2 + m3) * Lx) * ct
        - dth * (m1 * p.py + (m2 + m3) * Ly) * st
        - a * (df1 * ct * s1 + dth * c1 * st)
        - m3 * Lc2 * (df1 + df2) * s12 * ct
        - m3 * Lc2 * dth * c12 * st
    )
    c[1, 3] = (
        -dth * m3 * Lc2 * s12 * ct
        - dth * a * s1 * ct
        - m3 * Lc2 * (df1 + df2) * c12 * st
        - df1 * (m3 * L1 + m2 * Lc1) * c1 * st
    )
    c[1, 4] = -dth * m3 * Lc2 * s12 * ct - m3 * Lc2 * (df1 + df2) * c12 * st
    c[2, 2] = (
        (df1 + df2) * (I3xx - I3yy - m3 * Lc2**2) * s2f12 / 2
        + df1 * (I2xx - I2yy - m3 * L1**2 - m2 * Lc1**2) * xp.sin(2 * f1) / 2
        - df2 * m3 * L1 * Lc2 * s2 / 2
        - m3 * L1 * Lc2 * (df1 + 0.5 * df2) * s2f1f2
        - df1 * Ly * a * s1
        - m3 * Lc2 * Ly * (df1 + df2) * s12
    )
    c[2, 3] = (
        dth * (I2xx - I2yy - m2 * Lc1**2 - m3 * L1**2) * xp.sin(2 * f1) / 2
        + dth * (I3xx - I3yy - m3 * Lc2**2) * s2f12 / 2
        + m3 * Lc2 * Lx * (df1 + df2) * c12
        - m3 * Lc2 * Ly * dth * s12
        + Lx * a * df1 * c1
        - Ly * dth * a * s1
        - m3 * L1 * Lc2 * dth * s2f1f2
    )
    c[2, 4] = (
        dth * (I3xx - I3yy - m3 * Lc2**2) * s2f12 / 2
        + m3 * Lc2 * Lx * (df1 + df2) * c12
        - m3 * Lc2 * Ly * dth * s12
        - m3 * L1 * Lc2 * dth * s2 / 2
        - m3 * L1 * Lc2 * dth * s2f1f2 / 2
    )
    c[3, 2] = (
        dth * m3 * Ly * Lc2 * s12
        + dth * m3 * L1 * Lc2 * s2f1f2
        + dth * Ly * a * s1
        + 0.5 * dth * (m3 * L1**2 + m2 * Lc1**2 - I2xx + I2yy) * xp.sin(2 * f1)
        + 0.5 * dth * (m3 * Lc2**2 - I3xx + I3yy) * s2f12
    )
    c[3, 3] = -m3 * L1 * Lc2 * df2 * s2
    c[3, 4] = -m3 * L1 * Lc2 * (df1 + df2) * s2
    c[4, 2] = (
        0.5 * dth * (I3yy - I3xx + m3 * Lc2**2) * s2f12
        + dth * m3 * Lc2 * Ly * s12
        + 0.5 * m3 * L1 * Lc2 * dth * (s2 + s2f1f2)
    )
    c[4, 3] = m3 * L1 * Lc2 * df1 * s2
    return c


def G(p: DiffParams, q: np.ndarray | Sequence[Any], xp: ModuleType = np) -> np.ndarray:
    """Gravity vector (A.3)."""
    _, _, _, f1, f2 = q
    c1, c12 = xp.cos(f1), xp.cos(f1 + f2)
    return np.array(
        [
            0.0,
            0.0,
            0.0,
            p.m3 * p.g * (p.Lc2 * c12 + p.L1 * c1) + p.m2 * p.g * p.Lc1 * c1,
            p.m3 * p.g * p.Lc2 * c12,
        ]
    )


def A(q: np.ndarray | Sequence[Any]) -> np.ndarray:
    """Nonholonomic constraint row (8): A(q) q̇ = 0."""
    th = q[2]
    return np.array([[np.sin(th), -np.cos(th), 0.0, 0.0, 0.0]])


def S(q: np.ndarray | Sequence[Any]) -> np.ndarray:
    """S(q) of (9): q̇ = S(q) η, η = [v, θ̇, φ̇1, φ̇2]."""
    th = q[2]
    out = np.zeros((5, 4))
    out[0, 0], out[1, 0] = np.cos(th), np.sin(th)
    out[2, 1] = out[3, 2] = out[4, 3] = 1.0
    return out


def Sdot(q: np.ndarray | Sequence[Any], eta: np.ndarray | Sequence[Any]) -> np.ndarray:
    """dS/dt along q̇ = S η (the paper uses it in C̄ of (11); only θ̇ = η_2 enters)."""
    th, dth = q[2], eta[1]
    out = np.zeros((5, 4))
    out[0, 0], out[1, 0] = -np.sin(th) * dth, np.cos(th) * dth
    return out


def B(p: DiffParams, q: np.ndarray | Sequence[Any]) -> np.ndarray:
    """Input matrix (10): τ = B(q) τ_red, τ_red = [τ_d, τ_i, τ_1, τ_2]."""
    th = q[2]
    ct, st = np.cos(th), np.sin(th)
    R, L = p.R, p.L
    return np.array(
        [
            [ct / R, ct / R, 0.0, 0.0],
            [st / R, st / R, 0.0, 0.0],
            [L / R, -L / R, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


@dataclass(frozen=True)
class PaperReduced:
    """The reduced model (11) at one state, in η = [v, θ̇, φ̇1, φ̇2]."""

    D: np.ndarray  #: D̄ = Sᵀ D S
    C: np.ndarray  #: C̄ = Sᵀ D Ṡ + Sᵀ C S
    Ceta: np.ndarray  #: C̄ η
    G: np.ndarray  #: Ḡ = Sᵀ G
    P: np.ndarray  #: Sᵀ B (so that τ̄ = P τ_red)

    @property
    def h(self) -> np.ndarray:
        """C̄η + Ḡ: the velocity and gravity terms together."""
        return self.Ceta + self.G


def reduced(p: DiffParams, q: np.ndarray, eta: np.ndarray) -> PaperReduced:
    """The reduced model (11) from (A.1)-(A.3), (9), (10)."""
    Sq = S(q)
    qd = Sq @ eta
    Dq = D(p, q)
    Cbar = Sq.T @ Dq @ Sdot(q, eta) + Sq.T @ C(p, q, qd) @ Sq
    return PaperReduced(D=Sq.T @ Dq @ Sq, C=Cbar, Ceta=Cbar @ eta, G=Sq.T @ G(p, q), P=Sq.T @ B(p, q))


class PaperDiffModel:
    """The paper's printed model, usable where mmdyn expects a robot's reduced model.

    ``reduced(q, eta)`` and ``eta_dot(q, eta, tau)`` take mmdyn's Pinocchio ``q`` (converted
    with ``robot.coordinates``) and η = [v, ω, φ̇1, φ̇2], τ = [τ_d, τ_i, τ_1, τ_2].
    """

    def __init__(self, robot: MobileManipulator, params: DiffParams | None = None) -> None:
        if robot.base_kind != "differential" or robot.n_eta != 4:
            raise RobotMismatchError(
                "PaperDiffModel needs the diff robot (differential base, 2 arm joints): pass mmdyn.load('diff')"
            )
        self.robot = robot
        self.params = params or DiffParams.from_params(robot.description.params)

    def reduced(self, q: np.ndarray, eta: ArrayLike, *, coriolis_matrix: bool = False) -> PaperReduced:
        """The paper's reduced terms at mmdyn's Pinocchio ``q`` and η (``coriolis_matrix`` is ignored)."""
        return reduced(self.params, self.robot.coordinates(q), np.asarray(eta, dtype=float))

    def eta_dot(self, q: np.ndarray, eta: ArrayLike, tau: ArrayLike) -> np.ndarray:
        """η̇ = D̄⁻¹(P τ - C̄η - Ḡ) of the paper's model."""
        t = self.reduced(q, eta)
        return np.linalg.solve(t.D, t.P @ np.asarray(tau, dtype=float) - t.h)

    def v(self, q: np.ndarray, eta: ArrayLike) -> np.ndarray:
        """Kinematics are mmdyn's (the paper's S (9) in the base frame)."""
        return self.robot.v(q, eta)
