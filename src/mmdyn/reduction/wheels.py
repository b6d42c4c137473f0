r"""Wheeled bases: wheel geometry from a model, differential and omnidirectional drives.

Conventions (all in the **base frame** of the planar root joint, x forward, y left, z up):

* A wheel at centre ``p`` spins about the horizontal unit axis ``a`` with radius ``r``.
  Its rolling direction is ``d = (a × ẑ)/|a × ẑ|``: a positive spin rate ``θ̇`` rolls the
  wheel along ``+d``.  Its lever is ``ℓ = ẑ·(p × d)``, the yaw moment of a unit traction
  force along ``d``.
* Rolling without slipping along ``d`` ties the spin to the base twist
  ``(v_x, v_y, ω)`` (Pinocchio's planar-joint velocity, body frame):

  .. math:: r\,\dot\theta = d_x v_x + d_y v_y + \ell\,\omega .

  For three omniwheels this is the paper's :math:`\dot\theta = \bar R^{-1}\bar A^T \eta_m`
  (omni eq. 21) with :math:`\bar A` the columns ``[d; ℓ]``.
* A standard (non-omni) wheel also cannot slip sideways, along ``n = ẑ × d``:
  ``n·(v + ω ẑ × p) = 0``, the nonholonomic constraint (diff eq. 7).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..exceptions import BaseDetectionError, JointNotFoundError
from .maps import VelocityMap

__all__ = ["Wheel", "wheel_geometry", "DifferentialDrive", "OmniDrive"]

_TOL = 1e-9


@dataclass(frozen=True)
class Wheel:
    """A wheel's joint and geometry, in the base frame (SI units)."""

    joint: str
    v_index: int  #: its index in the tree velocity vector
    position: np.ndarray  #: wheel centre (m)
    axis: np.ndarray  #: unit spin axis
    radius: float  #: (m)

    @property
    def direction(self) -> np.ndarray:
        """Unit rolling direction d = a × ẑ (2-vector in the base xy plane)."""
        d = np.cross(self.axis, [0.0, 0.0, 1.0])[:2]
        return d / np.linalg.norm(d)

    @property
    def lever(self) -> float:
        """ℓ = ẑ·(p × d): yaw moment (m) of a unit traction force along d."""
        d = self.direction
        return float(self.position[0] * d[1] - self.position[1] * d[0])

    @property
    def traction_column(self) -> np.ndarray:
        """[d_x, d_y, ℓ]: the body wrench of a unit traction force (a column of Ā)."""
        return np.array([*self.direction, self.lever])


def _movable_joints(model: pin.Model) -> list[str]:
    return [model.names[j] for j in range(2, model.njoints)]


def wheel_geometry(
    model: pin.Model,
    joints: Sequence[str],
    *,
    cylinder_radii: Mapping[str, float] | None = None,
    child_links: Mapping[str, str] | None = None,
    radius: float | Mapping[str, float] | None = None,
) -> list[Wheel]:
    """Read each wheel's centre, axle and radius from ``model`` (planar root = joint 1).

    The radius is, in order of preference: ``radius`` (a number, or a mapping joint →
    number); the radius of a cylinder in the wheel link's collision/visual geometry; the
    height of the wheel centre above the root frame (taken as the ground plane).
    """
    data = model.createData()
    q0 = pin.neutral(model)
    pin.forwardKinematics(model, data, q0)
    base_inv = data.oMi[1].inverse()
    wheels = []
    for name in joints:
        if not model.existJointName(name):
            raise JointNotFoundError(name, _movable_joints(model), role="wheel joint")
        j = model.getJointId(name)
        if model.nvs[j] != 1 or model.nqs[j] not in (1, 2):
            raise BaseDetectionError(
                f"wheel joint {name!r} is a {model.joints[j].shortname()} with {model.nvs[j]} DOF; "
                f"a wheel joint must be revolute or continuous (1 DOF)"
            )
        if model.parents[j] != 1:
            raise BaseDetectionError(
                f"wheel joint {name!r} hangs from joint {model.names[model.parents[j]]!r}, not from the "
                f"base body; mmdyn needs wheels attached (through fixed joints only) to the root link"
            )
        placement = base_inv * data.oMi[j]
        motion = np.asarray(data.joints[j].S).reshape(6, -1)[:, 0]
        if np.linalg.norm(motion[:3]) > _TOL or np.linalg.norm(motion[3:]) < 0.5:
            raise BaseDetectionError(f"wheel joint {name!r} is not a rotation about a fixed axis")
        axis = placement.rotation @ motion[3:]
        axis = axis / np.linalg.norm(axis)
        if abs(axis[2]) > 1e-6:
            raise BaseDetectionError(
                f"wheel joint {name!r} spins about {np.round(axis, 6).tolist()} in the base frame; "
                f"a wheel axle must be horizontal"
            )
        position = placement.translation.copy()
        r = _radius(name, position, radius, cylinder_radii, child_links)
        wheels.append(Wheel(name, int(model.idx_vs[j]), position, axis, r))
    return wheels


def _radius(name, position, radius, cylinder_radii, child_links) -> float:
    if isinstance(radius, Mapping):
        radius = radius.get(name)
    if radius is not None:
        r = float(radius)
        if not r > 0:
            raise BaseDetectionError(f"wheel radius for {name!r} must be > 0, got {radius!r}")
        return r
    cyl = None
    if cylinder_radii and child_links and name in child_links:
        cyl = cylinder_radii.get(child_links[name])
    height = float(position[2])
    if cyl is not None:
        if height > 0 and abs(height - cyl) > 0.02 * cyl:
            warnings.warn(
                f"wheel {name!r}: its cylinder radius {cyl} m differs from its height above the root "
                f"frame {height:.6g} m; using the cylinder radius (pass wheel_radius= to choose)",
                stacklevel=4,
            )
        return float(cyl)
    if height > 0:
        return height
    raise BaseDetectionError(
        f"cannot tell the radius of wheel {name!r}: its link has no cylinder geometry and its centre "
        f"is not above the root frame; pass wheel_radius=<metres>"
    )


class DifferentialDrive(VelocityMap):
    r"""A (2,0) differential-drive base: two standard wheels on a common axle.

    Reduced velocities ``η_b = [v, ω]``: ``v`` (m/s) is the speed of the base-frame origin
    along the rolling direction ``d`` (the base x axis for the usual URDF), ``ω`` (rad/s)
    the yaw rate.  With ``c = p·d`` the axle's offset from the origin along ``d`` and
    ``n = ẑ × d``, the body twist and wheel rates are

    .. math::
        (v_x, v_y) = v\,d - c\,\omega\,n, \qquad
        \dot\theta_i = \frac{1}{r_i}\left(d_i \cdot (v_x, v_y) + \ell_i\,\omega\right).

    With Pinocchio's body-frame planar joint, S is constant (Ṡ = 0).  In the diff paper's
    world coordinates the same map is its eq. (9), ``ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω``
    (for c = 0).  Constraints: no side slip ``n·(v_x, v_y) + c ω = 0`` (eq. 7 in the base
    frame) and rolling ``d_i·(v_x, v_y) + ℓ_i ω - r_i θ̇_i = 0``.
    """

    def __init__(self, wheels: Sequence[Wheel], base_v_idx: Sequence[int] = (0, 1, 2)):
        if len(wheels) != 2:
            raise BaseDetectionError(
                f"a differential drive needs 2 wheel joints, got {len(wheels)}: {[w.joint for w in wheels]}"
            )
        w1, w2 = wheels
        if abs(np.cross(w1.axis, w2.axis)).max() > 1e-6:
            raise BaseDetectionError(
                f"wheels {w1.joint!r} and {w2.joint!r} have non-parallel axles "
                f"{np.round(w1.axis, 6).tolist()} and {np.round(w2.axis, 6).tolist()}: not a differential drive"
            )
        d = w1.direction
        if d[0] < -_TOL or (abs(d[0]) <= _TOL and d[1] < 0):
            d = -d  # "forward" is the rolling direction with a positive x component
        n = np.array([-d[1], d[0]])
        c1, c2 = float(w1.position[:2] @ d), float(w2.position[:2] @ d)
        if abs(c1 - c2) > 1e-6:
            raise BaseDetectionError(
                f"wheels {w1.joint!r} and {w2.joint!r} are not on a common axle (offsets {c1:.6g} m and "
                f"{c2:.6g} m along the rolling direction): they could not roll without slipping"
            )
        self.wheels = tuple(wheels)
        self.forward = d
        self.lateral = n
        self.axle_offset = c1
        self.names = ("v", "omega")
        self.units = ("m/s", "rad/s")
        self.joints = (None, None)
        self.constant = True
        self.v_idx = np.array([*base_v_idx, w1.v_index, w2.v_index], dtype=int)
        base = np.array([[d[0], -c1 * n[0]], [d[1], -c1 * n[1]], [0.0, 1.0]])
        wheel_rows = np.array([w.traction_column / w.radius for w in wheels]) @ base
        self._S = np.vstack([base, wheel_rows])
        lateral = np.array([n[0], n[1], c1, 0.0, 0.0])
        rolling = np.array(
            [[*w.traction_column, *(-w.radius if k == i else 0.0 for k in range(2))] for i, w in enumerate(wheels)]
        )
        self._A = np.vstack([lateral, rolling])

    def S(self, q):
        return self._S

    def constraints(self, q):
        return self._A

    @property
    def half_track(self) -> float:
        """Half the distance between the wheels along the axle (m)."""
        w1, w2 = self.wheels
        return float(abs((w1.position[:2] - w2.position[:2]) @ self.lateral)) / 2


class OmniDrive(VelocityMap):
    r"""A holonomic base on three (or more) omniwheels, each rolling freely sideways.

    ``frame="world"`` (default): ``η_b = [ẋ, ẏ, θ̇]``, world-frame rates, the omni paper's
    coordinates of eq. (26); ``S_b = blockdiag(R(θ)ᵀ, 1)`` maps them to Pinocchio's body
    twist and ``Ṡ_b = θ̇ · d(R(θ)ᵀ)/dθ``.  ``frame="body"``: ``η_b = [v_x, v_y, ω]``, the
    body twist ``η_m`` of the paper's appendix (eq. 23); ``S_b = I``.  In both, the wheel
    rates are ``θ̇ = R̄⁻¹ Āᵀ S_b η_b`` with Ā's columns ``[d_i; ℓ_i]`` (eq. 20-21).
    """

    def __init__(
        self,
        wheels: Sequence[Wheel],
        frame: str = "world",
        base_v_idx: Sequence[int] = (0, 1, 2),
        base_q_idx: int = 0,
    ):
        if len(wheels) < 3:
            raise BaseDetectionError(
                f"an omnidirectional base needs at least 3 wheels, got {len(wheels)}: {[w.joint for w in wheels]}"
            )
        if frame not in ("world", "body"):
            raise ValueError(f"frame must be 'world' or 'body', got {frame!r}")
        self.wheels = tuple(wheels)
        self.frame = frame
        self.A_bar = np.column_stack([w.traction_column for w in wheels])
        if np.linalg.matrix_rank(self.A_bar, tol=1e-9) < 3:
            raise BaseDetectionError(
                f"the omniwheels {[w.joint for w in wheels]} cannot move the base in every direction "
                f"(Ā = {np.round(self.A_bar, 6).tolist()} has rank < 3)"
            )
        self.R_bar = np.diag([w.radius for w in wheels])
        self._W = np.linalg.solve(self.R_bar, self.A_bar.T)  # R̄⁻¹ Āᵀ
        self._c = base_q_idx + 2  # cos θ; sin θ follows
        self.constant = frame == "body"
        self.names = ("xdot", "ydot", "thetadot") if frame == "world" else ("vx", "vy", "omega")
        self.units = ("m/s", "m/s", "rad/s")
        self.joints = (None, None, None)
        self.v_idx = np.array([*base_v_idx, *(w.v_index for w in wheels)], dtype=int)
        self._A = np.hstack([self.A_bar.T, -self.R_bar])
        if self.constant:
            self._S = np.vstack([np.eye(3), self._W])

    def base_S(self, q) -> np.ndarray:
        """S_b: η_b → body twist (3×3)."""
        if self.frame == "body":
            return np.eye(3)
        c, s = q[self._c], q[self._c + 1]
        return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])

    def S(self, q):
        if self.constant:
            return self._S
        Sb = self.base_S(q)
        return np.vstack([Sb, self._W @ Sb])

    def Sdot(self, q, eta):
        if self.constant:
            return np.zeros((len(self.v_idx), 3))
        c, s = q[self._c], q[self._c + 1]
        w = eta[2]
        Sb_dot = w * np.array([[-s, c, 0.0], [-c, -s, 0.0], [0.0, 0.0, 0.0]])
        return np.vstack([Sb_dot, self._W @ Sb_dot])

    def constraints(self, q):
        return self._A

    def dS_dq(self, q):
        r"""∂S_b/∂θ (the planar joint's ω direction, ``v_idx[2]``): ``[R'; W R']`` with
        ``R' = d(R(θ)ᵀ)/dθ``; S_b depends on no other coordinate (``{}`` in the body frame)."""
        if self.constant:
            return {}
        c, s = q[self._c], q[self._c + 1]
        Rp = np.array([[-s, c, 0.0], [-c, -s, 0.0], [0.0, 0.0, 0.0]])
        return {int(self.v_idx[2]): np.vstack([Rp, self._W @ Rp])}

    def dSdot_eta(self, q, eta):
        r"""``c_b = [I; W] θ̇ R' η_b``: ``∂c_b/∂θ = [I; W] θ̇ R'' η_b`` and
        ``∂c_b/∂η_b = [I; W] (θ̇ R' + (R' η_b) e_3ᵀ)``, ``R'' = d²(R(θ)ᵀ)/dθ² = -blockdiag(R(θ)ᵀ, 0)``."""
        if self.constant:
            return {}, np.zeros((len(self.v_idx), 3))
        c, s = q[self._c], q[self._c + 1]
        w = eta[2]
        Rp = np.array([[-s, c, 0.0], [-c, -s, 0.0], [0.0, 0.0, 0.0]])
        Rpp = np.array([[-c, -s, 0.0], [s, -c, 0.0], [0.0, 0.0, 0.0]])
        lift = np.vstack([np.eye(3), self._W])
        d_eta = w * Rp
        d_eta[:, 2] += Rp @ eta
        return {int(self.v_idx[2]): lift @ (w * (Rpp @ eta))}, lift @ d_eta
