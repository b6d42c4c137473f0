r"""Wheeled bases: wheel geometry from a model, and the base kinds' velocity maps.

Kinds: :class:`DifferentialDrive` (two coaxial standard wheels), :class:`SkidSteer`
(2k ≥ 4 wheels, the Kozłowski–Pazderski ICR slip model), :class:`OmniDrive` (the omni
paper's omniwheels) and its generalisation :class:`SwedishDrive` (roller angle γ per
wheel: 90° omniwheels, ±45° mecanum in X/O arrangements, :func:`mecanum_roller_angles`),
and :class:`PlanarBase` (no wheels; body-frame forces and yaw torque).  The models, their
conventions and what they neglect: ``docs/base-kinds.md``.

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

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..description.robots import warn_user
from ..exceptions import BaseDetectionError, InvalidArgumentError, JointNotFoundError
from .maps import VelocityMap

__all__ = [
    "AXLE_TILT_TOLERANCE",
    "axle_tilt",
    "horizontal_axle",
    "Wheel",
    "wheel_geometry",
    "DifferentialDrive",
    "OmniDrive",
    "SwedishDrive",
    "SkidSteer",
    "PlanarBase",
    "mecanum_roller_angles",
    "check_mecanum_angles",
]

_TOL = 1e-9

#: Largest tilt (rad) of a wheel's axle out of the base's ground plane that mmdyn accepts as
#: rounding: URDFs write ``rpy="-1.57 0 0"`` (8e-4 rad off) or ``rpy="3.14 0 0"`` (1.6e-3 off).
#: A wheel tilted by more than 1e-6 rad and at most this is used with its exact horizontal
#: axle (:func:`horizontal_axle`) and warned about; a larger tilt is refused.
AXLE_TILT_TOLERANCE = 5e-3

#: tilts (rad) up to this are taken as exact, silently
_SILENT_TILT = 1e-6


def axle_tilt(axis: np.ndarray) -> float:
    """The angle (rad) between the axle ``axis`` (base frame) and the base's ground (xy) plane."""
    a = np.asarray(axis, dtype=float)
    return float(np.arcsin(min(1.0, abs(a[2]) / np.linalg.norm(a))))


def horizontal_axle(axis: np.ndarray) -> np.ndarray:
    """The exact horizontal axle of ``axis`` (base frame): its projection onto the ground
    (xy) plane, normalised to a unit vector (z = 0 exactly)."""
    a = np.array([axis[0], axis[1], 0.0], dtype=float)
    return a / np.linalg.norm(a)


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
    through: Sequence[int] = (),
) -> list[Wheel]:
    """Read each wheel's centre, axle and radius from ``model`` (planar root = joint 1).

    ``through``: ids of joints on the base body a wheel may hang from (passive vertical
    suspension joints, :mod:`.passive`); otherwise a wheel's parent must be the base.

    The axle is the joint axis in the base frame; one tilted out of the ground plane by at
    most :data:`AXLE_TILT_TOLERANCE` (rounded ``rpy`` in the URDF) is replaced by its exact
    horizontal axle: the axle projected onto the ground (xy) plane, normalised
    (:func:`horizontal_axle`), with a warning above 1e-6 rad; a larger tilt is refused.

    The radius is, in order of preference: ``radius`` (a number, or a mapping joint →
    number); the radius of a cylinder in the wheel link's collision/visual geometry; the
    height of the wheel centre above the ground: the root frame, or a ``base_footprint`` link
    below it on the base body (:func:`ground_height`).
    """
    data = model.createData()
    q0 = pin.neutral(model)
    pin.forwardKinematics(model, data, q0)
    base_inv = data.oMi[1].inverse()
    ground = ground_height(model)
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
        if model.parents[j] != 1 and not (model.parents[j] in through and model.parents[model.parents[j]] == 1):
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
        tilt = axle_tilt(axis)
        if tilt > AXLE_TILT_TOLERANCE:
            raise BaseDetectionError(
                f"wheel joint {name!r} spins about {np.round(axis, 6).tolist()} in the base frame, "
                f"its axle tilted {tilt:.3g} rad ({np.degrees(tilt):.3g}°) from horizontal, more than the "
                f"{AXLE_TILT_TOLERANCE:g} rad mmdyn takes as rounding; make the axle horizontal in the URDF "
                f"(its joint <origin rpy> and <axis>)"
            )
        if tilt > _SILENT_TILT:
            warn_user(
                f"wheel {name!r}: its axle is tilted {tilt:.3g} rad ({np.degrees(tilt):.3g}°) from horizontal "
                f'(rounding in the URDF, e.g. rpy="-1.57 0 0"); using the horizontal axle '
                f"{np.round(horizontal_axle(axis), 6).tolist()}"
            )
        if tilt > 0.0:
            axis = horizontal_axle(axis)
        position = placement.translation.copy()
        r = _radius(name, position, radius, cylinder_radii, child_links, ground)
        wheels.append(Wheel(name, int(model.idx_vs[j]), position, axis, r))
    return wheels


#: Largest wheel radius (m) mmdyn accepts: ``wheel_radius=`` / ``--wheel-radius`` are checked against it.
MAX_WHEEL_RADIUS = 10.0


#: the link that marks the ground under a robot whose root link is above it (ROS REP 120)
FOOTPRINT_LINK = "base_footprint"


def ground_height(model: pin.Model) -> float:
    """The ground's height in the root frame (m): 0, or the height of a ``base_footprint``
    link fixed to the base body below its root (REP 120: Husky's root ``base_link`` is 0.132 m
    above its ``base_footprint``, on the ground)."""
    if not model.existFrame(FOOTPRINT_LINK):
        return 0.0
    frame = model.frames[model.getFrameId(FOOTPRINT_LINK)]
    z = float(frame.placement.translation[2])
    return z if frame.parentJoint == 1 and z < 0.0 else 0.0


def _radius(
    name: str,
    position: np.ndarray,
    radius: float | Mapping[str, float] | None,
    cylinder_radii: Mapping[str, float] | None,
    child_links: Mapping[str, str] | None,
    ground: float = 0.0,
) -> float:
    if isinstance(radius, Mapping):
        radius = radius.get(name)
    if radius is not None:
        r = float(radius)
        if not 0 < r <= MAX_WHEEL_RADIUS:
            raise BaseDetectionError(
                f"wheel radius for {name!r} must be a length in (0, {MAX_WHEEL_RADIUS:g}] m, got {radius!r}"
            )
        return r
    cyl = None
    if cylinder_radii and child_links and name in child_links:
        cyl = cylinder_radii.get(child_links[name])
    height = float(position[2]) - ground
    above = f"{FOOTPRINT_LINK!r}" if ground else "the root frame"
    if cyl is not None:
        if height > 0 and abs(height - cyl) > 0.02 * cyl:
            warn_user(
                f"wheel {name!r}: its cylinder radius {cyl} m differs from its height above {above} "
                f"{height:.6g} m; using the cylinder radius (pass wheel_radius= to choose)"
            )
        return float(cyl)
    if height > 0:
        return height
    raise BaseDetectionError(
        f"cannot tell the radius of wheel {name!r}: its link has no cylinder geometry and its centre "
        f"is not above the root frame; pass wheel_radius=<metres>"
    )


def _unicycle_block(d: np.ndarray, n: np.ndarray, c: float, wheels: Sequence[Wheel]) -> tuple[np.ndarray, np.ndarray]:
    """S and A of a base that moves along ``d`` and turns, with no velocity along ``n`` at the
    point ``c`` (m) along ``d`` from the body origin (a differential base's axle, a skid
    base's ICR line): η_b = [v, ω], S's wheel rows from each wheel's traction column over its
    radius, A = [that lateral row; each wheel's rolling row]."""
    base = np.array([[d[0], -c * n[0]], [d[1], -c * n[1]], [0.0, 1.0]])
    wheel_rows = np.array([w.traction_column / w.radius for w in wheels]) @ base
    k = len(wheels)
    lateral = np.concatenate([[n[0], n[1], c], np.zeros(k)])
    rolling = np.array(
        [[*w.traction_column, *(-w.radius if m == i else 0.0 for m in range(k))] for i, w in enumerate(wheels)]
    )
    return np.vstack([base, wheel_rows]), np.vstack([lateral, rolling])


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

    def __init__(self, wheels: Sequence[Wheel], base_v_idx: Sequence[int] = (0, 1, 2)) -> None:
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
                f"{c2:.6g} m along the rolling direction): they could not roll without slipping; pass the two "
                f"wheel joints of one axle (wheel_joints=[...]) or another base kind (base='skid', 'mecanum', ...)"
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
        self._S, self._A = _unicycle_block(d, n, c1, wheels)

    def S(self, q: np.ndarray) -> np.ndarray:
        """S_b, the base and wheel rows (see :meth:`VelocityMap.S`)."""
        return self._S

    def constraints(self, q: np.ndarray) -> np.ndarray:
        """A_b, the rolling (and no-slip) rows (see :meth:`VelocityMap.constraints`)."""
        return self._A

    @property
    def half_track(self) -> float:
        """Half the distance between the wheels along the axle (m)."""
        w1, w2 = self.wheels
        return float(abs((w1.position[:2] - w2.position[:2]) @ self.lateral)) / 2


def _parallel_axles(wheels: Sequence[Wheel]) -> bool:
    """Whether every wheel's axle is parallel to the first's (mecanum wheels' are; omniwheels' are not)."""
    a0 = wheels[0].axis if wheels else None
    return a0 is not None and all(abs(np.cross(a0, w.axis)).max() < 1e-6 for w in wheels[1:])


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
    ) -> None:
        if len(wheels) < 3:
            raise BaseDetectionError(
                f"an omnidirectional base needs at least 3 wheels, got {len(wheels)}: {[w.joint for w in wheels]}"
            )
        if frame not in ("world", "body"):
            raise InvalidArgumentError(f"frame must be 'world' or 'body', got {frame!r}")
        self.wheels = tuple(wheels)
        self.frame = frame
        self.A_bar = np.column_stack([self._column(i, w) for i, w in enumerate(wheels)])
        if np.linalg.matrix_rank(self.A_bar, tol=1e-9) < 3:
            raise BaseDetectionError(self._rank_message())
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

    def _column(self, i: int, wheel: Wheel) -> np.ndarray:
        """Column i of Ā: the base twist's rolling rate ``r θ̇_i`` per unit (v_x, v_y, ω)."""
        return wheel.traction_column

    def _rank_message(self) -> str:
        return (
            f"the omniwheels {[w.joint for w in self.wheels]} cannot move the base in every direction "
            f"(Ā = {np.round(self.A_bar, 6).tolist()} has rank < 3)"
            + (
                "; with parallel axles these are likely mecanum wheels (some vendors name them *omni_wheel*): "
                "pass base='mecanum' (X arrangement) or 'mecanum_o' (--base mecanum)"
                if _parallel_axles(self.wheels)
                else ""
            )
        )

    def base_S(self, q: np.ndarray) -> np.ndarray:
        """S_b: η_b → body twist (3×3)."""
        if self.frame == "body":
            return np.eye(3)
        c, s = q[self._c], q[self._c + 1]
        return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])

    def S(self, q: np.ndarray) -> np.ndarray:
        """S_b, the base and wheel rows (see :meth:`VelocityMap.S`)."""
        if self.constant:
            return self._S
        Sb = self.base_S(q)
        return np.vstack([Sb, self._W @ Sb])

    def Sdot(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Ṡ_b along η_b: θ̇ dS_b/dθ (zero in the body frame; see :meth:`VelocityMap.Sdot`)."""
        if self.constant:
            return np.zeros((len(self.v_idx), 3))
        c, s = q[self._c], q[self._c + 1]
        w = eta[2]
        Sb_dot = w * np.array([[-s, c, 0.0], [-c, -s, 0.0], [0.0, 0.0, 0.0]])
        return np.vstack([Sb_dot, self._W @ Sb_dot])

    def constraints(self, q: np.ndarray) -> np.ndarray:
        """A_b, the rolling (and no-slip) rows (see :meth:`VelocityMap.constraints`)."""
        return self._A

    def dS_dq(self, q: np.ndarray) -> dict[int, np.ndarray]:
        r"""∂S_b/∂θ (the planar joint's ω direction, ``v_idx[2]``): ``[R'; W R']`` with
        ``R' = d(R(θ)ᵀ)/dθ``; S_b depends on no other coordinate (``{}`` in the body frame)."""
        if self.constant:
            return {}
        c, s = q[self._c], q[self._c + 1]
        Rp = np.array([[-s, c, 0.0], [-c, -s, 0.0], [0.0, 0.0, 0.0]])
        return {int(self.v_idx[2]): np.vstack([Rp, self._W @ Rp])}

    def dSdot_eta(self, q: np.ndarray, eta: np.ndarray) -> tuple[dict[int, np.ndarray], np.ndarray]:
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


def _common_axes(wheels: Sequence[Wheel], kind: str) -> tuple[np.ndarray, np.ndarray]:
    """The wheels' common forward direction d₀ (positive x component) and n₀ = ẑ × d₀.

    Raises :class:`BaseDetectionError` naming the first wheel whose axle is not parallel to
    the first wheel's."""
    a0 = wheels[0].axis
    for w in wheels[1:]:
        if abs(np.cross(a0, w.axis)).max() > 1e-6:
            raise BaseDetectionError(
                f"a {kind} base needs parallel wheel axles: wheel {w.joint!r} spins about "
                f"{np.round(w.axis, 6).tolist()}, wheel {wheels[0].joint!r} about {np.round(a0, 6).tolist()} "
                f"(base frame); pass the right base kind (base='omni' or 'swedish' for Swedish wheels on "
                f"non-parallel axles)"
            )
    d = wheels[0].direction
    if d[0] < -_TOL or (abs(d[0]) <= _TOL and d[1] < 0):
        d = -d
    return d, np.array([-d[1], d[0]])


def mecanum_roller_angles(wheels: Sequence[Wheel], arrangement: str = "X") -> dict[str, float]:
    r"""The roller angles γ (degrees) of four (or 2k) mecanum wheels at the corners of a rectangle.

    With d₀ the common forward direction, n₀ = ẑ × d₀ (left) and ``(s_i, t_i)`` a wheel
    centre's coordinates along (d₀, n₀) about the wheels' centroid, the **X arrangement**
    has ``γ_i = -45°`` where ``s_i t_i > 0`` (front-left, rear-right) and ``+45°`` where
    ``s_i t_i < 0`` (front-right, rear-left): the textbook inverse kinematics

    .. math:: r\,\dot\theta_{FL,RR} = v_x - v_y \mp (l_x + l_y)\,\omega, \qquad
              r\,\dot\theta_{FR,RL} = v_x + v_y \pm (l_x + l_y)\,\omega

    (upper signs FL/FR, spin positive when the wheel rolls forward).  The **O arrangement**
    has the opposite angles (``l_x + l_y`` becomes ``l_x - l_y``: a square O base cannot
    turn).  Raises :class:`BaseDetectionError` for a wheel that is not at a corner.
    """
    if arrangement not in ("X", "O"):
        raise BaseDetectionError(f"mecanum arrangement must be 'X' or 'O', got {arrangement!r}")
    if len(wheels) < 4 or len(wheels) % 2:
        raise BaseDetectionError(
            f"a mecanum base needs 4 (or an even number of) wheels at the corners, got {len(wheels)}: "
            f"{[w.joint for w in wheels]}"
        )
    d, n = _common_axes(wheels, "mecanum")
    centre = np.mean([w.position[:2] for w in wheels], axis=0)
    out = {}
    for w in wheels:
        s, t = float((w.position[:2] - centre) @ d), float((w.position[:2] - centre) @ n)
        if abs(s) < 1e-6 or abs(t) < 1e-6:
            raise BaseDetectionError(
                f"mecanum wheel {w.joint!r} at ({s:.6g}, {t:.6g}) m (forward, left of the wheels' centre) is not "
                f"at a corner: its roller angle cannot be told from the X/O arrangement; pass "
                f"roller_angle_deg={{joint: angle}} with base='swedish'"
            )
        sign = -1.0 if s * t > 0 else 1.0
        out[w.joint] = 45.0 * sign * (1.0 if arrangement == "X" else -1.0)
    return out


def check_mecanum_angles(wheels: Sequence[Wheel], angles_deg: Mapping[str, float]) -> str:
    """The arrangement ("X" or "O") that ``angles_deg`` (joint → γ, degrees) follow.

    Raises :class:`BaseDetectionError` naming the wheel, its position and its angle if the
    angles are not ±45° in an X or O pattern (see :func:`mecanum_roller_angles`)."""
    ref = {a: mecanum_roller_angles(wheels, a) for a in ("X", "O")}

    def same(g: float, want: float) -> bool:  # γ and γ ± 180° are the same roller line
        r = (float(g) - want) % 180.0
        return min(r, 180.0 - r) < 1e-9

    bad = {a: [w for w in wheels if not same(angles_deg[w.joint], want[w.joint])] for a, want in ref.items()}
    for arrangement in ("X", "O"):
        if not bad[arrangement]:
            return arrangement
    best = "X" if len(bad["X"]) <= len(bad["O"]) else "O"
    d, n = _common_axes(wheels, "mecanum")
    centre = np.mean([w.position[:2] for w in wheels], axis=0)
    geo = "; ".join(
        f"{w.joint} at ({float((w.position[:2] - centre) @ d):.6g}, {float((w.position[:2] - centre) @ n):.6g}) m "
        f"has γ = {float(angles_deg[w.joint]):g}°, the {best} arrangement needs {ref[best][w.joint]:g}°"
        for w in bad[best]
    )
    raise BaseDetectionError(
        f"inconsistent mecanum roller angles (fit neither the X nor the O arrangement): {geo} "
        f"(positions: forward, left of the wheels' centre). Fix the angles, or pass base='swedish' with "
        f"roller_angle_deg={{joint: degrees}} for another pattern"
    )


class SwedishDrive(OmniDrive):
    r"""A holonomic base on N ≥ 3 Swedish wheels, wheel i with roller angle γ_i.

    The roller in contact turns freely about its axis; at the contact point that axis is
    the horizontal unit vector ``u_i = cos γ_i a_i + sin γ_i d_i`` (``a_i`` the wheel's
    spin axis, ``d_i = a_i × ẑ`` its rolling direction; flipping the joint axis flips both,
    so γ_i does not depend on the URDF's axis sign).  The hub's contact point may move only
    across the roller, ``u_i · (v_{p_i} - r_i θ̇_i d_i) = 0`` with ``v_{p_i} = (v_x, v_y) + ω ẑ × p_i``, i.e.

    .. math:: r_i \dot	heta_i = e_i \cdot v_{p_i}, \qquad e_i = d_i + \cot\gamma_i\, a_i ,

    so Ā's columns are ``[e_i; ẑ·(p_i × e_i)]`` and everything else is :class:`OmniDrive`'s
    (η_b world- or body-frame, ``S = [S_b; R̄⁻¹ Āᵀ S_b]``, constraint rows ``[Āᵀ, -R̄]``).
    γ = 90° (omniwheels) gives exactly :class:`OmniDrive`; γ = ±45° mecanum wheels
    (:func:`mecanum_roller_angles`).  ``|γ| < 360°``, no multiple of 180°: a roller parallel to the axle
    (γ = 0) would be a standard wheel.
    """

    def __init__(
        self,
        wheels: Sequence[Wheel],
        roller_angles_deg: Mapping[str, float] | Sequence[float] | float,
        frame: str = "world",
        base_v_idx: Sequence[int] = (0, 1, 2),
        base_q_idx: int = 0,
        kind: str = "swedish",
    ) -> None:
        names = [w.joint for w in wheels]
        if isinstance(roller_angles_deg, Mapping):
            missing = [n for n in names if n not in roller_angles_deg]
            if missing:
                raise BaseDetectionError(
                    f"no roller angle for wheel(s) {missing}: give roller_angle_deg={{joint: degrees}} for "
                    f"every wheel of {names}"
                )
            gam = [float(roller_angles_deg[n]) for n in names]
        elif isinstance(roller_angles_deg, (int, float, np.floating, np.integer)) or np.ndim(roller_angles_deg) == 0:
            gam = [float(roller_angles_deg)] * len(wheels)  # type: ignore[arg-type]  # a 0-d array
        else:
            gam = [float(g) for g in roller_angles_deg]  # type: ignore[union-attr]
            if len(gam) != len(wheels):
                raise BaseDetectionError(f"{len(gam)} roller angles for {len(wheels)} wheels {names}")
        for n, g in zip(names, gam):
            if not (np.isfinite(g) and abs(g) < 360.0) or abs(np.sin(np.radians(g))) < 1e-3:
                raise BaseDetectionError(
                    f"wheel {n!r}: roller angle {g!r}° is not a Swedish wheel's (rollers along the axle, "
                    f"γ = 0°, make a standard wheel); use an angle in (-360°, 360°) that is no multiple of 180°, "
                    f"e.g. 90 (omniwheel) or ±45 (mecanum)"
                )
        self.roller_angles_deg = tuple(gam)
        self.kind = kind
        super().__init__(wheels, frame=frame, base_v_idx=base_v_idx, base_q_idx=base_q_idx)

    def _column(self, i: int, wheel: Wheel) -> np.ndarray:
        g = self.roller_angles_deg[i]
        if g == 90.0 or g == -90.0:
            return wheel.traction_column  # exactly OmniDrive's column
        cot = float(np.cos(np.radians(g)) / np.sin(np.radians(g)))
        e = wheel.direction + cot * wheel.axis[:2]
        return np.array([e[0], e[1], float(wheel.position[0] * e[1] - wheel.position[1] * e[0])])

    def _rank_message(self) -> str:
        geo = "; ".join(
            f"{w.joint} at {np.round(w.position[:2], 6).tolist()} m, γ = {g:g}°"
            for w, g in zip(self.wheels, self.roller_angles_deg)
        )
        return (
            f"the {self.kind} wheels cannot move the base in every direction (Ā = "
            f"{np.round(self.A_bar, 6).tolist()} has rank < 3): {geo}. Check the roller angles (a mecanum "
            f"base: X arrangement, γ = -45° front-left/rear-right, +45° front-right/rear-left; an O "
            f"arrangement on a square footprint cannot turn)"
        )

    def roller_axes(self) -> np.ndarray:
        """Each wheel's roller axis at the contact point, ``u_i`` (N × 2, base frame)."""
        out = []
        for w, g in zip(self.wheels, self.roller_angles_deg):
            u = np.cos(np.radians(g)) * w.axis[:2] + np.sin(np.radians(g)) * w.direction
            out.append(u / np.linalg.norm(u))
        return np.array(out)


class SkidSteer(VelocityMap):
    r"""A skid-steered base: 2k ≥ 4 standard wheels on parallel axles, k per side, the wheels of
    a side turning together; the Kozłowski–Pazderski instantaneous-centre-of-rotation model.

    A skid-steered base turns only by slipping sideways.  Kozłowski & Pazderski (2004,
    "Modeling and control of a 4-wheel skid-steering mobile robot", Int. J. Appl. Math.
    Comput. Sci. 14(4)) close the kinematics with two assumptions: (1) no longitudinal
    slip, every wheel's contact point has zero velocity along its rolling direction
    ``d_i``; (2) the instantaneous centre of rotation lies on the lateral line
    ``s = x_ICR`` (along the forward direction d₀ from the wheels' centroid), i.e. the
    base point there has no lateral velocity:

    .. math:: n_0 \cdot (v_x, v_y) + c\,\omega = 0, \qquad c = ar s + x_{ICR}

    (``s̄`` the centroid's offset from the base origin along d₀).  ``x_ICR`` is a constant
    parameter (``icr_offset``, metres, default 0: the ICR abreast the wheels' centroid,
    the symmetric-load case) with ``|x_ICR|`` within the wheelbase (their stability
    condition).  Reduced velocities ``η_b = [v, ω]`` (forward speed of the base origin
    along d₀, yaw rate) as for :class:`DifferentialDrive`; the wheel rates are
    ``θ̇_i = (d_i·(v_x, v_y) + ℓ_i ω)/r_i``.  S is constant.  The wheels then slip
    sideways at ``n₀·v_{p_i} = ω (p_i·d₀ - c)``: the wheels ahead of the ICR line slide one
    way, those behind it the other.

    The model neglects: the tyre forces that the slip produces (lateral friction, the
    resistive yaw moment that makes turning cost torque), longitudinal slip, load transfer
    and the dependence of x_ICR on speed, yaw rate and load, wheel deformation and terrain.
    The dynamics are those of the rigid tree on the constraint manifold, as for the other
    kinds: a lower bound on the torque a real skid-steer needs to turn.
    """

    def __init__(self, wheels: Sequence[Wheel], icr_offset: float = 0.0, base_v_idx: Sequence[int] = (0, 1, 2)) -> None:
        names = [w.joint for w in wheels]
        if len(wheels) < 4 or len(wheels) % 2:
            raise BaseDetectionError(
                f"a skid-steered base needs an even number ≥ 4 of wheels (k per side), got {len(wheels)}: {names}"
            )
        d, n = _common_axes(wheels, "skid-steered")
        centre = np.mean([w.position[:2] for w in wheels], axis=0)
        s = np.array([(w.position[:2] - centre) @ d for w in wheels])
        t = np.array([(w.position[:2] - centre) @ n for w in wheels])
        left = [i for i in range(len(wheels)) if t[i] > 1e-6]
        right = [i for i in range(len(wheels)) if t[i] < -1e-6]
        if len(left) != len(right) or len(left) + len(right) != len(wheels):
            raise BaseDetectionError(
                "a skid-steered base needs as many wheels left as right of its centre line: "
                + "; ".join(f"{w.joint} {t[i]:+.6g} m left" for i, w in enumerate(wheels))
            )
        for side in (left, right):
            w0 = wheels[side[0]]
            for i in side[1:]:
                w = wheels[i]
                if abs(t[i] - t[side[0]]) > 1e-6 or abs(w.radius - w0.radius) > 1e-9:
                    raise BaseDetectionError(
                        f"skid-steer wheels {w0.joint!r} and {w.joint!r} are on one side but would not turn "
                        f"together: lateral offsets {t[side[0]]:.6g} m and {t[i]:.6g} m, radii {w0.radius:.6g} m "
                        f"and {w.radius:.6g} m (the same side's wheels need the same lateral offset and radius)"
                    )
        icr_offset = float(icr_offset)
        if not np.isfinite(icr_offset) or icr_offset < s.min() - 1e-12 or icr_offset > s.max() + 1e-12:
            raise BaseDetectionError(
                f"icr_offset = {icr_offset!r} m: the instantaneous centre of rotation must lie within the wheelbase, "
                f"[{s.min():.6g}, {s.max():.6g}] m from the wheels' centre along the forward direction"
            )
        self.wheels = tuple(wheels)
        self.forward, self.lateral = d, n
        self.icr_offset = icr_offset
        self.centre = centre
        self.icr_line = float(centre @ d) + icr_offset  # c: offset of the ICR line from the base origin
        self.left = tuple(wheels[i].joint for i in left)
        self.right = tuple(wheels[i].joint for i in right)
        self.names = ("v", "omega")
        self.units = ("m/s", "rad/s")
        self.joints = (None, None)
        self.constant = True
        self.v_idx = np.array([*base_v_idx, *(w.v_index for w in wheels)], dtype=int)
        c = self.icr_line
        self._S, self._A = _unicycle_block(d, n, c, wheels)

    def S(self, q: np.ndarray) -> np.ndarray:
        """S_b, the base and wheel rows (see :meth:`VelocityMap.S`)."""
        return self._S

    def constraints(self, q: np.ndarray) -> np.ndarray:
        """A_b, the rolling (and no-slip) rows (see :meth:`VelocityMap.constraints`)."""
        return self._A

    @property
    def half_track(self) -> float:
        """Half the distance between the left and right wheels (m)."""
        t = [float((w.position[:2] - self.centre) @ self.lateral) for w in self.wheels]
        return (max(t) - min(t)) / 2


class PlanarBase(OmniDrive):
    r"""A holonomic base with no wheels in the model: the planar root joint's three velocities
    are the reduced ones, driven by a body-frame force (F_x, F_y) and a yaw torque τ_z.

    For bases whose wheels are abstracted away or fixed in the URDF.  ``frame="world"``:
    ``η_b = [ẋ, ẏ, θ̇]`` and ``S_b = blockdiag(R(θ)ᵀ, 1)`` as :class:`OmniDrive`; ``"body"``:
    ``η_b = [v_x, v_y, ω]``, ``S_b = I``.  No constraint rows.  The actuators are the planar
    joint's generalised forces, which for Pinocchio's body-frame planar joint are exactly the
    body-frame force and yaw torque (:data:`ACTUATORS`).
    """

    ACTUATORS = ("base_force_x", "base_force_y", "base_torque_z")

    def __init__(self, frame: str = "world", base_v_idx: Sequence[int] = (0, 1, 2), base_q_idx: int = 0) -> None:
        if frame not in ("world", "body"):
            raise InvalidArgumentError(f"frame must be 'world' or 'body', got {frame!r}")
        self.wheels = ()
        self.frame = frame
        self.A_bar = np.zeros((3, 0))
        self.R_bar = np.zeros((0, 0))
        self._W = np.zeros((0, 3))
        self._c = base_q_idx + 2
        self.constant = frame == "body"
        self.names = ("xdot", "ydot", "thetadot") if frame == "world" else ("vx", "vy", "omega")
        self.units = ("m/s", "m/s", "rad/s")
        self.joints = (None, None, None)
        self.v_idx = np.array(list(base_v_idx), dtype=int)
        self._A = np.zeros((0, 3))
        if self.constant:
            self._S = np.eye(3)
