r"""Passive off-centred casters that follow the base through their rolling constraints.

A caster is a **swivel** joint (continuous, vertical axis through ``p_s`` on the base body)
carrying a **wheel** joint (continuous, horizontal spin axis ``a``) whose centre sits a
horizontal trail ``o`` (``|o| = d > 0``) from the swivel axis, radius ``r``.  With the
swivel angle β (``o(β) = R_z(σβ) o₀``, ``a(β) = R_z(σβ) a₀``, σ = ±1 the swivel axis'
direction), the base's body twist ``v_b = [v_x, v_y, ω]`` (the planar root joint's
velocity) and ``perp(x) = ẑ × x``, the contact point's horizontal velocity is

.. math::
    v_c = \underbrace{[I_2 \;\; \mathrm{perp}(p_s + o)]}_{N(β)}\, v_b
          + \underbrace{[σ\,\mathrm{perp}(o) \;\; r\,\mathrm{perp}(a)]}_{M(β)}
            \begin{bmatrix}\dot β \\ \dot φ\end{bmatrix} = 0
    \quad\Rightarrow\quad
    \begin{bmatrix}\dot β \\ \dot φ\end{bmatrix} = K(β)\, v_b,\; K = -M^{-1} N

(rolling and no lateral slip of the caster wheel).  ``det M = σ r (o × a)·ẑ``: a zero
trail (``d = 0``) leaves β̇ undetermined, a :class:`~mmdyn.exceptions.CasterGeometryError`.
So casters add configuration (β, φ), not reduced velocities, and their inertia is counted
through ``Sᵀ M S``.

:class:`CasteredBase` wraps the base's velocity map: its S stacks the base block and, for
each caster, ``K(β) S_b[0:3]`` (the base rows of the base block), so S is no longer
``S₀ R_b(θ)`` and the compiled path (:func:`~.form.fast_form`) does not apply.  Ṡ is
analytic (``dK/dβ = -M⁻¹(dM/dβ K + dN/dβ)``); ∂S/∂q and ∂(Ṡη)/∂q come from the finite
difference fallback of :mod:`.derivatives` (``dS_dq``/``dSdot_eta`` return None).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..exceptions import CasterGeometryError
from .maps import VelocityMap
from .wheels import ground_height

__all__ = ["Caster", "CasteredBase", "caster_geometry"]


def _perp(x: np.ndarray) -> np.ndarray:
    return np.array([-x[1], x[0]])


@dataclass(frozen=True)
class Caster:
    """One caster's geometry in the base frame at β = 0 (metres)."""

    swivel: str
    wheel: str
    swivel_q: int  # index of cos β in q
    swivel_v: int
    wheel_v: int
    position: np.ndarray  # p_s: the swivel axis in the base plane
    trail: np.ndarray  # o₀: wheel centre minus swivel axis, horizontal
    axis: np.ndarray  # a₀: the spin axis, horizontal unit vector
    sigma: float  # +1: swivel axis up, -1: down
    radius: float

    @property
    def offset(self) -> float:
        """The trail d = |o₀| (m)."""
        return float(np.linalg.norm(self.trail))

    def _rot(self, q: np.ndarray) -> np.ndarray:
        c, s = q[self.swivel_q], q[self.swivel_q + 1]
        s = self.sigma * s
        return np.array([[c, -s], [s, c]])

    def K(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(K(β), dK/dβ): ``[β̇, φ̇] = K v_b``, shape (2, 3) each."""
        R = self._rot(q)
        o, a = R @ self.trail, R @ self.axis
        M = np.column_stack([self.sigma * _perp(o), self.radius * _perp(a)])
        N = np.column_stack([np.eye(2), _perp(self.position + o)])
        Minv = np.linalg.inv(M)
        K = -Minv @ N
        do, da = self.sigma * _perp(o), self.sigma * _perp(a)
        dM = np.column_stack([self.sigma * _perp(do), self.radius * _perp(da)])
        dN = np.column_stack([np.zeros((2, 2)), _perp(do)])
        dK = -Minv @ (dM @ K + dN)
        return K, dK


def caster_geometry(
    model: pin.Model,
    pairs: Sequence[tuple[str, str]],
    *,
    cylinder_radii: Mapping[str, float] | None = None,
    child_links: Mapping[str, str] | None = None,
) -> list[Caster]:
    """Read each ``(swivel, wheel)`` caster's geometry from ``model`` at its neutral
    configuration; the radius is the wheel link's cylinder radius, else the wheel
    centre's height above the ground (the root frame, or a ``base_footprint`` fixed below it:
    :func:`~mmdyn.reduction.wheels.ground_height`, as for the driven wheels).  Errors name the joints and the
    geometry (a zero trail, a tilted swivel, a spin axis that is not horizontal)."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    base_inv = data.oMi[1].inverse()
    ground = ground_height(model)
    out = []
    for swivel, wheel in pairs:
        js, jw = model.getJointId(swivel), model.getJointId(wheel)
        if model.parents[js] != 1 or model.parents[jw] != js:
            raise CasterGeometryError(
                f"caster {swivel!r}/{wheel!r}: the swivel must hang from the base body and the wheel from the "
                f"swivel; lock it instead (casters='lock')"
            )
        Ts, Tw = base_inv * data.oMi[js], base_inv * data.oMi[jw]
        zs = Ts.rotation @ np.asarray(data.joints[js].S).reshape(6, -1)[3:, 0]
        aw = Tw.rotation @ np.asarray(data.joints[jw].S).reshape(6, -1)[3:, 0]
        if abs(abs(zs[2]) - 1.0) > 1e-9:
            raise CasterGeometryError(
                f"caster swivel {swivel!r}: its axis {np.round(zs, 6).tolist()} (base frame) is not vertical; "
                f"a caster's swivel turns about the base's z axis: fix the joint's <axis>/<origin rpy> in the URDF, "
                f"or lock the caster (casters='lock')"
            )
        if abs(aw[2]) > 1e-9:
            raise CasterGeometryError(
                f"caster wheel {wheel!r}: its spin axis {np.round(aw, 6).tolist()} (base frame) is not horizontal: "
                f"fix the joint's <axis>/<origin rpy> in the URDF, or lock the caster (casters='lock')"
            )
        trail = (Tw.translation - Ts.translation)[:2]
        link = (child_links or {}).get(wheel)
        height = float(Tw.translation[2]) - ground
        radius = (cylinder_radii or {}).get(link, height) if link else height
        d = float(np.linalg.norm(trail))
        if d < 1e-6:
            raise CasterGeometryError(
                f"caster {swivel!r} (swivel) / {wheel!r} (wheel): the wheel centre is {d:.3g} m from the swivel "
                f"axis (trail d = 0, radius r = {radius:.4g} m): a zero-offset caster's swivel rate does not follow "
                f"from the base motion. Fix the URDF's wheel joint origin (an off-centred caster has d > 0), or "
                f"lock the caster (casters='lock')"
            )
        if not radius > 0:
            cylinder = bool(link) and link in (cylinder_radii or {})
            where = "its link's cylinder" if cylinder else "its centre's height above the ground"
            raise CasterGeometryError(
                f"caster wheel {wheel!r}: radius {radius:.4g} m (from {where}); it must be > 0: give the wheel "
                f"link a <cylinder> collision or visual of its radius, or lock the caster (casters='lock')"
            )
        a = aw[:2] / np.linalg.norm(aw[:2])
        if abs(trail[0] * a[1] - trail[1] * a[0]) < 1e-6 * d:
            raise CasterGeometryError(
                f"caster {swivel!r}/{wheel!r}: the spin axis {np.round(a, 6).tolist()} is parallel to the trail "
                f"{np.round(trail, 6).tolist()} m: the wheel would roll around the swivel axis; fix the wheel "
                f"joint's <axis> in the URDF (it spins about the axle, across the trail), or lock the caster "
                f"(casters='lock')"
            )
        out.append(
            Caster(
                swivel,
                wheel,
                int(model.idx_qs[js]),
                int(model.idx_vs[js]),
                int(model.idx_vs[jw]),
                Ts.translation[:2].copy(),
                trail,
                a,
                float(np.sign(zs[2])),
                float(radius),
            )
        )
    return out


class CasteredBase(VelocityMap):
    """The base's velocity map with passive casters following it (see the module doc)."""

    def __init__(self, base: VelocityMap, casters: Sequence[Caster]) -> None:
        self.base = base
        self.casters = tuple(casters)
        self.names, self.units, self.joints = base.names, base.units, base.joints
        extra = [i for c in self.casters for i in (c.swivel_v, c.wheel_v)]
        self.v_idx = np.concatenate([base.v_idx, np.asarray(extra, dtype=int)])
        self.constant = False
        pos = {int(i): k for k, i in enumerate(base.v_idx)}
        self._rows = np.array([pos[i] for i in (0, 1, 2)], dtype=int)  # the root joint's rows
        self._nb = len(base.v_idx)

    def _K(self, q: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        pairs = [c.K(q) for c in self.casters]
        return np.vstack([k for k, _ in pairs]), [dk for _, dk in pairs]

    def S(self, q: np.ndarray) -> np.ndarray:
        """The base block, then each caster's swivel and wheel rows ``K(q)`` times the root twist."""
        Sb = self.base.S(q)
        K, _ = self._K(q)
        return np.vstack([Sb, K @ Sb[self._rows]])

    def Sdot(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """dS/dt along ``v = S η`` (see :meth:`VelocityMap.Sdot`)."""
        Sb, Sbd = self.base.S(q), self.base.Sdot(q, eta)
        T, Td = Sb[self._rows], Sbd[self._rows]
        vb = T @ eta
        K, dKs = self._K(q)
        rows = [Sbd]
        for i, dK in enumerate(dKs):
            beta_dot = K[2 * i] @ vb
            rows.append(dK * beta_dot @ T + K[2 * i : 2 * i + 2] @ Td)
        return np.vstack(rows)

    def constraints(self, q: np.ndarray) -> np.ndarray:
        """The base's rows and each caster's rolling rows (see :meth:`VelocityMap.constraints`)."""
        Ab = self.base.constraints(q)
        n = 2 * len(self.casters)
        K, _ = self._K(q)
        top = np.hstack([Ab, np.zeros((Ab.shape[0], n))])
        low = np.zeros((n, self._nb + n))
        low[:, self._rows] = -K
        low[:, self._nb :] = np.eye(n)
        return np.vstack([top, low])

    def dS_dq(self, q: np.ndarray) -> dict[int, np.ndarray] | None:
        """None: no analytic form, finite differences (see the module docstring)."""
        return None  # finite differences (see the module doc)

    def dSdot_eta(self, q: np.ndarray, eta: np.ndarray) -> tuple[dict[int, np.ndarray], np.ndarray] | None:
        """None: no analytic form, finite differences (see the module docstring)."""
        return None
