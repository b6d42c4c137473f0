r"""mmdyn's conventions, and conversions between base-velocity frames.

Units
    SI everywhere: m, kg, s, rad, N, N·m, kg·m².  Angles in radians.

Frames
    * World: z up, gravity ``-9.81 ẑ`` (the parameter files' ``gravity``).
    * Base frame: the URDF root link, x forward, y left, z up, origin on the ground (for the
      built-in robots: under the axle midpoint for diff, under the base CoM for omni).
    * Arm link frames: x along the link, z along the joint axis (both papers).

Configuration ``q`` (Pinocchio layout, ``robot.nq`` entries)
    The root link is attached to the world by a Pinocchio planar joint:
    ``q[0:4] = [x, y, cos θ, sin θ]``, world-frame position and heading.  Continuous
    joints (wheels) are ``[cos φ, sin φ]``; revolute joints with limits are one angle.
    Hence ``nq != nv``: move a configuration with ``pinocchio.integrate`` (or
    ``robot.integrate``), never ``q + v*dt``.

Velocity ``v`` (``robot.nv`` entries)
    ``v[0:3] = [v_x, v_y, ω]``: the base twist in the **base (body) frame**; then the
    joint rates.  World-frame rates are ``ẋ = cos θ v_x - sin θ v_y``,
    ``ẏ = sin θ v_x + cos θ v_y``, ``θ̇ = ω`` (:func:`body_to_world`; the planar rotation
    ``R(θ)`` itself: :func:`rotation`, component-wise :func:`rotate` and :func:`rotate_back`).  MuJoCo and Drake
    use world-frame planar velocities; convert with :func:`world_mass_matrix` and
    :func:`world_bias`.

Reduced velocity ``η`` (``robot.n_eta`` entries, named by ``robot.eta_names``)
    ``v = S(q) η``.  Differential base: ``[v, ω]`` (forward speed of the base origin, yaw
    rate), the diff paper's η.  Omni base: ``[ẋ, ẏ, θ̇]`` world frame (omni eq. 26) by
    default, or ``[v_x, v_y, ω]`` body frame (the appendix, eq. 23) with
    ``base_velocity="body"``.  Then the independent joints' rates.

Wheels
    A positive wheel spin rolls the wheel (and the base) along its rolling direction
    ``d = a × ẑ``, ``a`` the spin axis.  Diff: both axles along +y, so positive spin of
    either wheel drives the robot forward (the paper's τ_d, τ_i > 0 push forward).  Omni:
    wheel i rolls along column i of Ā (eq. 20), θ̇ = R̄⁻¹ Āᵀ η_m (eq. 21).

Torques ``τ`` (``robot.nu`` entries, named by ``robot.actuator_names``)
    Joint torques of the actuated joints (URDF transmissions), in N·m.  Diff:
    ``[τ_d, τ_i, τ_1, τ_2]`` (right wheel, left wheel, shoulder, elbow), the paper's
    τ_red.  Omni: ``[τ_4, τ_5, τ_6, τ_1, τ_2, τ_3]`` (three wheels, then the arm), the
    order of eq. (26).  The paper's world-frame ``B(q)`` corresponds to mmdyn's
    ``P = Sᵀ B`` (B selects the actuated joints of the tree).
"""

from __future__ import annotations

from typing import overload

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "base_pose",
    "rotation",
    "rotate",
    "rotate_back",
    "body_to_world",
    "world_to_body",
    "world_velocity_map",
    "world_mass_matrix",
    "world_bias",
]


def base_pose(q: np.ndarray) -> tuple[float, float, float]:
    """``(x, y, θ)`` of the planar base from a Pinocchio configuration."""
    return float(q[0]), float(q[1]), float(np.arctan2(q[3], q[2]))


def rotation(theta: float) -> np.ndarray:
    """``R(θ)``, the base heading's 3×3 rotation about z: world rates = ``R(θ)`` body twist."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotate(theta: ArrayLike, x: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The planar rotation ``R(θ) [x, y]`` component-wise: ``(c x - s y, s x + c y)``.

    Broadcasts over arrays (a run's headings and vectors); body → world for a base twist's
    ``(v_x, v_y)``.  Written out rather than a matrix product, so that the result is the
    same floating-point number wherever the rotation is needed.
    """
    c, s = np.cos(theta), np.sin(theta)
    return c * x - s * y, s * x + c * y


def rotate_back(theta: ArrayLike, x: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``R(θ)ᵀ [x, y]`` component-wise: ``(c x + s y, -s x + c y)`` (world → body; broadcasts)."""
    c, s = np.cos(theta), np.sin(theta)
    return c * x + s * y, -s * x + c * y


def body_to_world(theta: float, twist_body: ArrayLike) -> np.ndarray:
    """Base twist ``[v_x, v_y, ω]`` (body) to world rates ``[ẋ, ẏ, θ̇]``."""
    return rotation(theta) @ np.asarray(twist_body, dtype=float)


def world_to_body(theta: float, rates_world: ArrayLike) -> np.ndarray:
    """World rates ``[ẋ, ẏ, θ̇]`` to the base twist ``[v_x, v_y, ω]`` (body)."""
    return rotation(theta).T @ np.asarray(rates_world, dtype=float)


@overload
def world_velocity_map(theta: float, nv: int, theta_dot: None = None) -> np.ndarray: ...
@overload
def world_velocity_map(theta: float, nv: int, theta_dot: float) -> tuple[np.ndarray, np.ndarray]: ...
def world_velocity_map(
    theta: float, nv: int, theta_dot: float | None = None
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """``T(θ)`` with ``v = T(θ) q̇_w`` (q̇_w: world-frame base rates, then joint rates).

    With ``theta_dot`` also returns ``Ṫ = θ̇ dT/dθ``.
    """
    T = np.eye(nv)
    T[:3, :3] = rotation(theta).T
    if theta_dot is None:
        return T
    c, s = np.cos(theta), np.sin(theta)
    Tdot = np.zeros((nv, nv))
    Tdot[:2, :2] = theta_dot * np.array([[-s, c], [-c, -s]])
    return T, Tdot


def world_mass_matrix(M_body: np.ndarray, theta: float) -> np.ndarray:
    """Mass matrix in world-frame base rates: ``M_w = Tᵀ M T``."""
    T = world_velocity_map(theta, M_body.shape[0])
    return T.T @ M_body @ T


def world_bias(M_body: np.ndarray, h_body: np.ndarray, theta: float, qdot_world: np.ndarray) -> np.ndarray:
    """Bias force in world-frame rates: ``h_w = Tᵀ (M Ṫ q̇_w + h(q, T q̇_w))``.

    ``h_body`` is Pinocchio's ``nle(q, v)`` at ``v = T q̇_w``.  With it,
    ``M_w q̈_w + h_w = Tᵀ τ`` (generalized forces transform with Tᵀ: same power).
    """
    T, Tdot = world_velocity_map(theta, M_body.shape[0], theta_dot=qdot_world[2])
    return T.T @ (M_body @ Tdot @ qdot_world + h_body)
