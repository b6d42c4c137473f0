r"""The diff paper's references: base path + end-effector height and pitch → q_d, η_d, η̇_d.

The robot (Pérez-Fuentevilla et al., Fig. 1) is a (2,0) differential base carrying a 2-link arm whose
links move in the vertical plane through the base's x axis.  Given

* a base path ``(x_d, y_d)(t)`` (:mod:`.planar`): the heading θ_d, speed v_d and yaw rate
  θ̇_d follow from it (eqs. (2), (4), (32) with the heading rate corrected);
* the end effector's height ``z_ef,d(t)`` (m) and pitch ``ψ_ef,d(t)`` (rad, eq. (3):
  ψ_ef = φ1 + φ2),

the arm angles are the paper's inverse kinematics (5):

.. math::

    \phi_{1d} = \arcsin a, \quad a = \frac{z_{ef,d} - R - h/2 - L_2 \sin\psi_{ef,d}}{L_1},
    \qquad \phi_{2d} = \psi_{ef,d} - \phi_{1d},

with exact rates ``φ̇1 = ȧ/√(1-a²)``, ``φ̈1 = ä/√(1-a²) + a ȧ²/(1-a²)^{3/2}``.  A target
with ``|a| ≥ 1`` is out of the arm's reach (or on its boundary, where φ̇1 is undefined):
:class:`~mmdyn.exceptions.UnreachableTargetError` names the time and by how much.

Desired coordinates ``q_d = [x_d, y_d, θ_d, φ1_d, φ2_d]`` (the paper's q, world frame)
and reduced velocities ``η_d = [v_d, θ̇_d, φ̇1_d, φ̇2_d]`` (the paper's η = Sᵀ(q_d) q̇_d,
mmdyn's diff η), with η̇_d.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ...exceptions import TrajectoryError, UnreachableTargetError
from ...trajectories import Heading, Lemniscate, PlanarPath, ReferenceSample, circle, heading, lissajous
from ...trajectories.harmonic import Harmonic

if TYPE_CHECKING:
    from ...robot import MobileManipulator

__all__ = [
    "ArmGeometry",
    "DiffReference",
    "diff_paper_reference",
    "DIFF_TRAJECTORIES",
]

#: The diff paper's three trajectories (Sec. 4).
DIFF_TRAJECTORIES = ("circle", "lemniscate", "lissajous")


@dataclass(frozen=True)
class ArmGeometry:
    """The diff robot's geometry that the IK (5) and the end-effector position (1) use (m).

    ``R`` wheel radius, ``h`` chassis height (the shoulder is at R + h/2 above the ground),
    ``L1``, ``L2`` link lengths, ``Lx``, ``Ly`` the shoulder's offsets (body frame
    (L_y, L_x), see ``urdf/README.md``).
    """

    R: float
    h: float
    L1: float
    L2: float
    Lx: float = 0.0
    Ly: float = 0.0

    def __post_init__(self) -> None:
        vals = {k: getattr(self, k) for k in ("R", "h", "L1", "L2", "Lx", "Ly")}
        bad = {k: v for k, v in vals.items() if not np.isfinite(float(v))}
        if bad:
            raise TrajectoryError(f"ArmGeometry: lengths must be finite (m), got {bad}")
        if not self.L1 > 0:
            raise TrajectoryError(
                f"ArmGeometry: the first link length L1 must be > 0 (m) (the IK (5) divides by it), got {self.L1!r}"
            )

    @classmethod
    def from_robot(cls, robot: MobileManipulator) -> ArmGeometry:
        """From a diff robot's parameter table (``robot.description.params``)."""
        p = robot.description.params
        try:
            arm = p["arm"]
            return cls(
                R=float(p["wheels"]["radius"]), h=float(p["chassis"]["height"]),
                L1=float(arm["link1"]["length"]), L2=float(arm["link2"]["length"]),
                Lx=float(arm["L_x"]), Ly=float(arm["L_y"]),
            )  # fmt: skip
        except (KeyError, TypeError) as exc:
            from ...exceptions import ParameterError

            raise ParameterError(
                f"{robot.name}: the diff references need the diff paper's parameters (wheels.radius, "
                f"chassis.height, arm.link1/link2.length, arm.L_x, arm.L_y); missing {exc}"
            ) from None

    @property
    def shoulder_height(self) -> float:
        """R + h/2 (m)."""
        return self.R + self.h / 2

    def z_range(self, psi: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Reachable end-effector heights (m) at pitch ψ (rad): R + h/2 + L2 sin ψ ∓ L1."""
        c = self.shoulder_height + self.L2 * np.sin(np.asarray(psi, dtype=float))
        return c - self.L1, c + self.L1

    def end_effector(self, coords: ArrayLike) -> np.ndarray:
        """Eq. (1): world end-effector position (m) at ξ = [x, y, θ, φ1, φ2] (shape (..., 5))."""
        c = np.asarray(coords, dtype=float)
        x, y, th, f1, f2 = (c[..., i] for i in range(5))
        reach = self.Ly + self.L1 * np.cos(f1) + self.L2 * np.cos(f1 + f2)
        ct, st = np.cos(th), np.sin(th)
        return np.stack(
            [
                x + reach * ct - self.Lx * st,
                y + reach * st + self.Lx * ct,
                self.shoulder_height + self.L1 * np.sin(f1) + self.L2 * np.sin(f1 + f2),
            ],
            axis=-1,
        )

    def ik(
        self, t: ArrayLike, z: Sequence[np.ndarray], psi: Sequence[np.ndarray]
    ) -> list[tuple[np.ndarray, np.ndarray]]:
        """IK (5) with derivatives: ``[(φ1, φ2), (φ̇1, φ̇2), (φ̈1, φ̈2)]``.

        ``z`` and ``psi`` are ``[value, rate, acceleration]`` arrays at times ``t``.
        Raises :class:`UnreachableTargetError` if ``|a| ≥ 1`` anywhere.
        """
        z0, z1, z2 = z
        p0, p1, p2 = psi
        L1, L2 = self.L1, self.L2
        a = (z0 - self.shoulder_height - L2 * np.sin(p0)) / L1
        bad = np.abs(a) >= 1.0
        if np.any(bad):
            flat_a = np.ravel(np.broadcast_to(a, np.shape(a)))
            k = int(np.argmax(np.abs(flat_a)))
            tt = np.ravel(np.broadcast_to(np.asarray(t, dtype=float), np.shape(a)))
            first = int(np.flatnonzero(np.ravel(bad))[0])
            zk = float(np.ravel(np.broadcast_to(z0, np.shape(a)))[k])
            pk = float(np.ravel(np.broadcast_to(p0, np.shape(a)))[k])
            lo, hi = self.z_range(pk)
            excess = L1 * (abs(flat_a[k]) - 1.0)
            side = "above the highest" if flat_a[k] > 0 else "below the lowest"
            limit = float(hi if flat_a[k] > 0 else lo)
            raise UnreachableTargetError(
                f"end-effector target out of reach from t = {tt[first]:.6g} s; worst at t = {tt[k]:.6g} s: "
                f"z_ef,d = {zk:.6g} m with ψ_ef,d = {pk:.6g} rad needs sin φ1 = {flat_a[k]:.6g} "
                f"(|sin φ1| must be < 1), i.e. {excess:.6g} m {side} reachable height {limit:.6g} m "
                f"(at that ψ the arm reaches z in [{float(lo):.6g}, {float(hi):.6g}] m); lower the target or "
                f"change ψ_ef,d",
                t=float(tt[k]),
                excess=float(excess),
            )
        a1 = (z1 - L2 * np.cos(p0) * p1) / L1
        a2 = (z2 - L2 * (np.cos(p0) * p2 - np.sin(p0) * p1**2)) / L1
        c = np.sqrt(1.0 - a * a)
        f1 = np.arcsin(a)
        f1d = a1 / c
        f1dd = a2 / c + a * a1**2 / c**3
        return [(f1, p0 - f1), (f1d, p1 - f1d), (f1dd, p2 - f1dd)]


class DiffReference:
    """A diff-robot reference: base path, end-effector height z_ef,d(t) and pitch ψ_ef,d(t).

    ``ref(t)`` is a :class:`~.sample.ReferenceSample` with ``q = [x_d, y_d, θ_d, φ1_d, φ2_d]``
    (θ_d wrapped to (-π, π]), ``eta = [v_d, θ̇_d, φ̇1_d, φ̇2_d]`` and their rates.

    Args:
        path: the base path.
        z: z_ef,d(t) (m).   psi: ψ_ef,d(t) (rad).
        arm: the robot's :class:`ArmGeometry`.
        v_min: below this base speed (m/s) the heading is undefined (error).
        name: for plots and messages.
    """

    def __init__(
        self, path: PlanarPath, z: Harmonic, psi: Harmonic, arm: ArmGeometry, *, v_min: float = 1e-6, name: str = "diff"
    ) -> None:
        self.path, self.z, self.psi, self.arm = path, z, psi, arm
        if not (np.isfinite(v_min) and v_min > 0):
            raise TrajectoryError(f"v_min must be a finite speed > 0 (m/s), got {v_min!r}")
        self.v_min = float(v_min)
        self.name = name
        self.names = ("x", "y", "theta", "phi1", "phi2")

    def heading(self, t: ArrayLike) -> Heading:
        """The base heading θ_d(t) and its derivatives along the path (:func:`~.planar.heading`)."""
        return heading(self.path, t, v_min=self.v_min)

    def __call__(self, t: ArrayLike) -> ReferenceSample:
        t = np.asarray(t, dtype=float)
        p = self.path.derivatives(t, 3)
        hd = heading(self.path, t, v_min=self.v_min)
        (f1, f2), (f1d, f2d), (f1dd, f2dd) = self.arm.ik(t, self.z.derivatives(t, 2), self.psi.derivatives(t, 2))
        q = np.stack([p[0][..., 0], p[0][..., 1], hd.theta, f1, f2], axis=-1)
        qd = np.stack([p[1][..., 0], p[1][..., 1], hd.theta_dot, f1d, f2d], axis=-1)
        qdd = np.stack([p[2][..., 0], p[2][..., 1], hd.theta_ddot, f1dd, f2dd], axis=-1)
        eta = np.stack([hd.v, hd.theta_dot, f1d, f2d], axis=-1)
        eta_dot = np.stack([hd.v_dot, hd.theta_ddot, f1dd, f2dd], axis=-1)
        return ReferenceSample(t=t, q=q, qdot=qd, qddot=qdd, eta=eta, eta_dot=eta_dot)

    def end_effector(self, t: ArrayLike) -> np.ndarray:
        """The desired end-effector position (m, world frame), eq. (1) at q_d(t)."""
        return self.arm.end_effector(self(t).q)


def diff_paper_reference(name: str, arm: ArmGeometry) -> DiffReference:
    """The diff paper's trajectory ``name`` (``"circle"`` (33), ``"lemniscate"`` (34) or
    ``"lissajous"`` (35)-(37)) with its end-effector references, centre (2, 3) m."""
    if name == "circle":  # (33), ψ_ef,d = 0, z_ef,d = 0.35 m
        return DiffReference(
            circle((2.0, 3.0), 1.5, 1.0), Harmonic.constant(0.35), Harmonic.constant(0.0), arm, name=name
        )
    if name == "lemniscate":  # (34), a = 2, ψ_ef,d = 0, z_ef,d = 0.35 m
        return DiffReference(
            Lemniscate((2.0, 3.0), 2.0), Harmonic.constant(0.35), Harmonic.constant(0.0), arm, name=name
        )
    if name == "lissajous":  # (35) ω_x = 2, ω_y = 3, δ = 0, A_x = 2, A_y = 1; (36) A_ψ = 0.5; (37) A_z = 0.04, b = 0.4
        psi = Harmonic.sin(0.5, 1.0, -np.pi / 2, offset=0.5)
        z = Harmonic.sin(0.04, 1.0, 0.0, offset=0.4)
        return DiffReference(lissajous((2.0, 3.0), 2.0, 1.0, 2.0, 3.0, 0.0), z, psi, arm, name=name)
    raise TrajectoryError(f"unknown diff trajectory {name!r}; give one of the paper's: {', '.join(DIFF_TRAJECTORIES)}")
