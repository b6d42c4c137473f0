"""The velocity map of steered standard wheels with zero offset (Campion (1,1) and (1,2)):
:class:`SteeredBase`, and how the steer joints are found (:func:`steer_mounts`).  The base
kinds that use it, their conventions and singularities: :mod:`mmdyn.bases.steered`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import BaseDetectionError
from .maps import VelocityMap
from .wheels import Wheel

__all__ = ["SteeredWheel", "SteeredBase", "steer_mounts", "steered_wheels"]

_H = 1e-20  # the complex step


def _perp(x: np.ndarray) -> np.ndarray:
    return np.array([-x[1], x[0]])


def _cross(a: np.ndarray, b: np.ndarray) -> Any:
    return a[0] * b[1] - a[1] * b[0]


def _motion_axis(model: pin.Model, data: pin.Data, j: int) -> np.ndarray | None:
    """Joint ``j``'s rotation axis in the base frame (neutral configuration), None unless a pure rotation."""
    motion = np.asarray(data.joints[j].S).reshape(6, -1)[:, 0]
    if np.linalg.norm(motion[:3]) > 1e-9 or np.linalg.norm(motion[3:]) < 0.5:
        return None
    axis = (data.oMi[1].inverse() * data.oMi[j]).rotation @ motion[3:]
    return np.asarray(axis / np.linalg.norm(axis))


def steer_mounts(model: pin.Model) -> tuple[int, ...]:
    """Ids of the steer joints of ``model``: 1-DOF joints on the base body turning about a
    vertical axis whose child joint is a wheel (a rotation about a horizontal axis)."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    out = []
    for j in range(2, model.njoints):
        if model.parents[j] != 1 or model.nvs[j] != 1:
            continue
        axis = _motion_axis(model, data, j)
        if axis is None or abs(abs(axis[2]) - 1.0) > 1e-9:
            continue
        kids = [k for k in range(j + 1, model.njoints) if model.parents[k] == j and model.nvs[k] == 1]
        for k in kids:
            wa = _motion_axis(model, data, k)
            if wa is not None and abs(wa[2]) < 1e-6:
                out.append(j)
                break
    return tuple(out)


@dataclass(frozen=True)
class SteeredWheel:
    """A steered wheel: its spin joint's :class:`~mmdyn.reduction.wheels.Wheel` (at β = 0)
    and its steer joint (SI units, base frame)."""

    wheel: Wheel
    steer: str  #: the steer joint's name
    steer_q: int  #: its index in q (the angle, or cos β of a continuous joint)
    steer_nq: int  #: 1 (revolute) or 2 (continuous: cos β, sin β)
    steer_v: int  #: its index in v
    sigma: float  #: +1 steer axis up, -1 down

    @property
    def position(self) -> np.ndarray:
        """The contact point (= the wheel centre's) position in the base plane (m)."""
        return np.asarray(self.wheel.position[:2])

    def angle(self, q: np.ndarray) -> float:
        """The steering angle β (rad) in ``q``."""
        i = self.steer_q
        return float(q[i]) if self.steer_nq == 1 else float(np.arctan2(q[i + 1], q[i]))

    def heading(self, beta: Any) -> np.ndarray:
        """The rolling direction ``d(β) = R_z(σβ) d₀`` (real or complex β)."""
        d0 = self.wheel.direction
        c, s = np.cos(self.sigma * beta), np.sin(self.sigma * beta)
        return np.array([c * d0[0] - s * d0[1], s * d0[0] + c * d0[1]])


def steered_wheels(model: pin.Model, wheels: Sequence[Wheel]) -> tuple[list[Wheel], list[SteeredWheel]]:
    """Split ``wheels`` into fixed ones (on the base body) and steered ones (under a steer
    joint), checking the zero offset."""
    mounts = set(steer_mounts(model))
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    fixed, steered = [], []
    for w in wheels:
        jw = model.getJointId(w.joint)
        js = model.parents[jw]
        if js not in mounts:
            fixed.append(w)
            continue
        name = model.names[js]
        axis = _motion_axis(model, data, js)
        assert axis is not None
        placement = data.oMi[1].inverse() * data.oMi[js]
        offset = float(np.linalg.norm(placement.translation[:2] - w.position[:2]))
        if offset > 1e-6:
            raise BaseDetectionError(
                f"steered wheel {w.joint!r}: its centre is {offset:.3g} m from the axis of steer joint {name!r}; "
                f"mmdyn's steered bases need zero offset (fix the wheel joint's origin; a passive off-centred "
                f"wheel is a caster: name its joints *caster*)"
            )
        steered.append(
            SteeredWheel(
                w, name, int(model.idx_qs[js]), int(model.nqs[js]), int(model.idx_vs[js]), float(np.sign(axis[2]))
            )
        )
    return fixed, steered


class SteeredBase(VelocityMap):
    """The velocity map of a base with zero-offset steered wheels (see the module docstring):
    ``mode`` "1,1" (a fixed axle and one steered wheel) or "1,2" (steered wheels only)."""

    def __init__(self, fixed: Sequence[Wheel], steered: Sequence[SteeredWheel]) -> None:
        self.fixed = tuple(fixed)
        self.steered = tuple(steered)
        self.wheels = (*self.fixed, *(s.wheel for s in self.steered))
        self.steer_joints = tuple(s.steer for s in self.steered)
        self.constant = False
        self.mode = "1,1" if self.fixed else "1,2"
        nf, ns = len(self.fixed), len(self.steered)
        self.v_idx = np.array(
            [0, 1, 2, *(w.v_index for w in self.wheels), *(s.steer_v for s in self.steered)], dtype=int
        )
        self._spin = 3 + np.arange(nf + ns)  # rows of the spins (fixed, then steered)
        self._steer = 3 + nf + ns + np.arange(ns)  # rows of the steering rates
        if self.mode == "1,1":
            self._init_11()
        else:
            self._init_12()

    # ------------------------------------------------------------------ geometry
    def _init_11(self) -> None:
        if len(self.steered) != 1:
            raise BaseDetectionError(
                f"base='steered' (Campion (1,1)) takes one fixed axle and ONE steered wheel, got "
                f"{len(self.steered)} steered ({list(self.steer_joints)}); model an Ackermann pair as a bicycle "
                f"(one steered wheel on the centre line), or use base='swerve' (steered wheels only)"
            )
        w0 = self.fixed[0]
        d = w0.direction
        for w in self.fixed[1:]:
            if abs(_cross(w.direction, d)) > 1e-6 or abs(float((w.position[:2] - w0.position[:2]) @ d)) > 1e-6:
                raise BaseDetectionError(
                    f"fixed wheels {w0.joint!r} and {w.joint!r} are not on one axle: a (1,1) steered base has "
                    f"one fixed axle; pass its wheels and the steered one (wheel_joints=[...])"
                )
        s = self.steered[0]
        n = _perp(d)
        pr, ps = w0.position[:2], s.position
        self.axle_lateral = n
        self.Q = np.array([[1.0, 0.0, -ps[1]], [0.0, 1.0, ps[0]], [n[0], n[1], float(n @ _perp(pr))]])
        self.wheelbase = float(abs((ps - pr) @ d))
        if self.wheelbase < 1e-6:
            raise BaseDetectionError(
                f"steered wheel {s.wheel.joint!r} is on the fixed axle's line (wheelbase {self.wheelbase:.3g} m): "
                f"its steering would not turn the base; it must be ahead of or behind the axle"
            )
        self._Qinv = np.linalg.inv(self.Q)
        self.names = ("u", s.steer)
        self.units = ("m/s", "rad/s")
        self.joints = (None, None)

    def _init_12(self) -> None:
        if len(self.steered) < 2:
            raise BaseDetectionError(
                f"base='swerve' (Campion (1,2)) needs two or more steered wheels, got {len(self.steered)} "
                f"({list(self.steer_joints)}); a single steered wheel needs a fixed axle (base='steered')"
            )
        P = np.array([s.position for s in self.steered])
        if min(np.linalg.norm(P[i] - P[k]) for i in range(len(P)) for k in range(i)) < 1e-6:
            raise BaseDetectionError(f"steered wheels {list(self.steer_joints)}: two share a contact point")
        self.reference = self.steered[0].steer
        self._r = P - P[0]  # r_k = p_k − p_a
        self.names = ("u", self.steered[0].steer, "kappa_dot")
        self.units = ("m/s", "rad/s", "1/(m·s)")
        self.joints = (None, None, None)

    def angles(self, q: np.ndarray) -> np.ndarray:
        """The steering angles β (rad) in ``q``, in the order of :attr:`steer_joints`."""
        return np.array([s.angle(q) for s in self.steered])

    def kappa(self, beta: Any) -> Any:
        """(1,2) the reference wheel's path curvature κ (1/m) from the steering angles: the
        least-squares solution of ``d_k × (d_a + κ perp(r_k)) = 0`` over the other wheels."""
        D = [s.heading(b) for s, b in zip(self.steered, beta)]
        m = [D[k] @ self._r[k] for k in range(1, len(D))]
        c = [_cross(D[0], D[k]) for k in range(1, len(D))]
        den = sum(mk * mk for mk in m)
        if abs(den) < 1e-12:
            raise BaseDetectionError(
                f"swerve base: every axle passes through the reference wheel {self.reference!r} (its ICR): the "
                f"curvature κ is infinite, a singular configuration; steer away from it"
            )
        return sum(mk * ck for mk, ck in zip(m, c)) / den

    def _S_beta(self, beta: Any) -> np.ndarray:
        """S_b as a function of the steering angles (real, or complex for the complex step)."""
        dtype = complex if np.iscomplexobj(beta) else float
        S = np.zeros((len(self.v_idx), self.n_eta), dtype=dtype)
        D = [s.heading(b) for s, b in zip(self.steered, beta)]
        if self.mode == "1,1":
            T = self._Qinv @ np.array([D[0][0], D[0][1], 0.0])
            S[0:3, 0] = T
            for i, w in enumerate(self.fixed):
                S[self._spin[i], 0] = (w.traction_column @ T) / w.radius
            S[self._spin[-1], 0] = 1.0 / self.steered[0].wheel.radius
            S[self._steer[0], 1] = 1.0
            return S
        kap = self.kappa(beta)
        pa, da = self.steered[0].position, D[0]
        S[0:3, 0] = [da[0] + kap * pa[1], da[1] - kap * pa[0], kap]
        nf = len(self.fixed)
        for k, s in enumerate(self.steered):
            g = da + kap * _perp(self._r[k])
            S[self._spin[nf + k], 0] = (D[k] @ g) / s.wheel.radius
            if k == 0:
                S[self._steer[0], 1] = 1.0
                continue
            gg = g @ g
            if abs(gg) < 1e-12:
                raise BaseDetectionError(
                    f"swerve base: the ICR is at steered wheel {s.wheel.joint!r}'s contact point, where its "
                    f"steering angle is undefined (a singular configuration); steer away from it"
                )
            S[self._steer[k], 1] = s.sigma * self.steered[0].sigma * (g @ da) / gg
            S[self._steer[k], 2] = s.sigma * (g @ self._r[k]) / gg
        return S

    # ------------------------------------------------------------------ the map
    def S(self, q: np.ndarray) -> np.ndarray:
        """S_b: the base twist, the spins and the steering rates from η_b."""
        return self._S_beta(self.angles(q))

    def Sdot(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """dS/dt along ``v = S η``: the complex-step derivative of S(β) along β̇ = (S η)'s steer rows."""
        beta = self.angles(q)
        beta_dot = (self._S_beta(beta) @ eta)[self._steer]
        return np.asarray(self._S_beta(beta + 1j * _H * beta_dot).imag / _H)

    def _coordination(self, beta: Any) -> Any:
        """(1,2) ``d_k × g_k`` for the wheels other than the reference (zero when coordinated)."""
        kap = self.kappa(beta)
        D = [s.heading(b) for s, b in zip(self.steered, beta)]
        return np.array([_cross(D[k], D[0] + kap * _perp(self._r[k])) for k in range(1, len(D))])

    def constraints(self, q: np.ndarray) -> np.ndarray:
        """Rolling and no-lateral-slip rows of every wheel (one lateral row for the fixed axle)
        and, for (1,2), the differential of the steering coordination ``d_k × g_k = 0``."""
        beta = self.angles(q)
        nv = len(self.v_idx)
        rows = []
        heads = [(w, w.direction) for w in self.fixed] + [(s.wheel, s.heading(b)) for s, b in zip(self.steered, beta)]
        for i, (w, d) in enumerate(heads):
            row = np.zeros(nv)
            row[0:3] = [d[0], d[1], float(d @ _perp(w.position[:2]))]
            row[self._spin[i]] = -w.radius
            rows.append(row)
        lateral = heads[:1] if self.fixed else []
        lateral += [(s.wheel, s.heading(b)) for s, b in zip(self.steered, beta)]
        for w, d in lateral:
            n = _perp(d)
            row = np.zeros(nv)
            row[0:3] = [n[0], n[1], float(n @ _perp(w.position[:2]))]
            rows.append(row)
        if self.mode == "1,2" and len(self.steered) > 2:
            grad = np.column_stack(
                [self._coordination(beta + 1j * _H * e).imag / _H for e in np.eye(len(self.steered))]
            )
            for g in grad:
                row = np.zeros(nv)
                row[self._steer] = g
                rows.append(row)
        return np.array(rows)

    def close(self, q: np.ndarray) -> np.ndarray:
        """``q`` with the steering angles coordinated (a copy): (1,2) every wheel but the
        reference turned to its angle for the ICR given by β_a and κ(q), the branch (forward
        or reversed wheel) nearest its angle in ``q``; (1,1) ``q`` unchanged."""
        q = np.array(q, dtype=float)
        if self.mode == "1,1":
            return q
        beta = self.angles(q)
        kap = self.kappa(beta)
        da = self.steered[0].heading(beta[0])
        for k in range(1, len(self.steered)):
            s = self.steered[k]
            g = da + kap * _perp(self._r[k])
            if g @ g < 1e-24:
                continue  # the ICR at this wheel: any angle
            d0 = s.wheel.direction
            psi = s.sigma * float(np.arctan2(_cross(d0, g), d0 @ g))
            b = psi + np.pi * np.round((beta[k] - psi) / np.pi)
            if s.steer_nq == 1:
                q[s.steer_q] = b
            else:
                q[s.steer_q : s.steer_q + 2] = [np.cos(b), np.sin(b)]
        return q

    def icr(self, q: np.ndarray) -> np.ndarray | None:
        """The instantaneous centre of rotation in the base frame (m), None for a straight motion."""
        S = self.S(q)
        vx, vy, w = S[0:3, 0]
        if abs(w) < 1e-12:
            return None
        return np.array([-vy / w, vx / w])

    def dS_dq(self, q: np.ndarray) -> dict[int, np.ndarray] | None:
        """None: no analytic form, finite differences (see the module docstring)."""
        return None

    def dSdot_eta(self, q: np.ndarray, eta: np.ndarray) -> tuple[dict[int, np.ndarray], np.ndarray] | None:
        """None: no analytic form, finite differences (see the module docstring)."""
        return None
