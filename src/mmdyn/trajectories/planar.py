r"""Planar base paths with exact derivatives, and the heading a differential base needs.

A :class:`PlanarPath` gives ``p(t) = (x_d, y_d)`` (world frame, m) and its first three
time derivatives.  A (2,0) differential base can only move along its heading, so the
reference heading, speed and yaw rate follow from the path (diff paper, eqs. (2), (4),
(32)):

.. math::

    \theta_d = \operatorname{atan2}(\dot y_d, \dot x_d), \qquad
    v_d = \sqrt{\dot x_d^2 + \dot y_d^2}, \qquad
    \dot\theta_d = \frac{\dot x_d \ddot y_d - \ddot x_d \dot y_d}{v_d^2},

    \dot v_d = \frac{\dot x_d \ddot x_d + \dot y_d \ddot y_d}{v_d}, \qquad
    \ddot\theta_d = \frac{\dot x_d \dddot y_d - \dddot x_d \dot y_d}{v_d^2}
      - 2\,\dot\theta_d\,\frac{\dot v_d}{v_d}.

The paper prints the heading rate (32) as ``(ẋ_d ẏ_d - ẍ_d ẏ_d)/v_d²``, which is not the
derivative of atan2(ẏ_d, ẋ_d) (a misprint: on a straight line at constant speed it gives
ẋ_d ẏ_d / v_d² = ½ sin 2θ_d instead of 0); mmdyn uses the true derivative above, tested
against finite differences of atan2.
All of it is undefined where the path stops (v_d = 0): :func:`heading` refuses with
:class:`~mmdyn.exceptions.UndefinedHeadingError`, naming the time and the speed.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..exceptions import UndefinedHeadingError
from .harmonic import Harmonic

__all__ = ["PlanarPath", "HarmonicPath", "Lemniscate", "circle", "lissajous", "Heading", "heading"]


class PlanarPath(ABC):
    """A base path p(t) = (x_d, y_d) in the world frame (m), t in s."""

    @abstractmethod
    def derivatives(self, t, order: int = 3) -> list[np.ndarray]:
        """``[p, ṗ, p̈, p⃛][:order+1]``, each of shape ``t.shape + (2,)`` (m/sᵏ)."""

    def __call__(self, t) -> np.ndarray:
        return self.derivatives(t, 0)[0]


class HarmonicPath(PlanarPath):
    """x_d(t), y_d(t) as :class:`~.harmonic.Harmonic` signals (circle, Lissajous)."""

    def __init__(self, x: Harmonic, y: Harmonic, name: str = "path"):
        self.x, self.y, self.name = x, y, name

    def derivatives(self, t, order: int = 3):
        t = np.asarray(t, dtype=float)
        return [np.stack([self.x(t, k), self.y(t, k)], axis=-1) for k in range(order + 1)]


def circle(center=(2.0, 3.0), radius: float = 1.5, omega: float = 1.0) -> HarmonicPath:
    """Diff paper (33): x_d = x_c + r cos(ωt), y_d = y_c + r sin(ωt) (ω = 1 rad/s in the paper)."""
    if not radius > 0 or not omega != 0:
        raise ValueError(f"circle: radius must be > 0 and omega != 0, got {radius!r}, {omega!r}")
    xc, yc = center
    return HarmonicPath(Harmonic.cos(radius, omega, offset=xc), Harmonic.sin(radius, omega, offset=yc), "circle")


def lissajous(center=(2.0, 3.0), ax: float = 2.0, ay: float = 1.0, wx: float = 2.0, wy: float = 3.0,
              delta: float = 0.0) -> HarmonicPath:
    """Diff paper (35): x_d = x_c + A_x sin(ω_x t), y_d = y_c + A_y sin(ω_y t + δ)."""
    xc, yc = center
    return HarmonicPath(Harmonic.sin(ax, wx, offset=xc), Harmonic.sin(ay, wy, delta, offset=yc), "lissajous")


@dataclass(frozen=True)
class Lemniscate(PlanarPath):
    r"""Lemniscate of Bernoulli, diff paper (34), with s = ωt (ω = 1 rad/s in the paper):

    x_d = x_c + a sin s / (1 + cos² s),   y_d = y_c + a sin s cos s / (1 + cos² s).

    Derivatives of the quotients N/Δ by Leibniz' rule on N = f Δ, with
    Δ = 1 + cos² s = 3/2 + cos(2s)/2.
    """

    center: tuple[float, float] = (2.0, 3.0)
    a: float = 2.0
    omega: float = 1.0
    name: str = "lemniscate"

    def derivatives(self, t, order: int = 3):
        if order > 3:
            raise ValueError("Lemniscate gives derivatives up to order 3")
        s = self.omega * np.asarray(t, dtype=float)
        a = self.a
        den = [1.5 + 0.5 * np.cos(2 * s), -np.sin(2 * s), -2 * np.cos(2 * s), 4 * np.sin(2 * s)]
        num_x = [a * np.sin(s), a * np.cos(s), -a * np.sin(s), -a * np.cos(s)]
        num_y = [0.5 * a * np.sin(2 * s), a * np.cos(2 * s), -2 * a * np.sin(2 * s), -4 * a * np.cos(2 * s)]
        out = []
        for num, c in ((num_x, self.center[0]), (num_y, self.center[1])):
            f = [num[0] / den[0]]
            f.append((num[1] - f[0] * den[1]) / den[0])
            f.append((num[2] - 2 * f[1] * den[1] - f[0] * den[2]) / den[0])
            f.append((num[3] - 3 * f[2] * den[1] - 3 * f[1] * den[2] - f[0] * den[3]) / den[0])
            f = [f[k] * self.omega**k for k in range(4)]
            f[0] = f[0] + c
            out.append(f)
        return [np.stack([out[0][k], out[1][k]], axis=-1) for k in range(order + 1)]


@dataclass(frozen=True)
class Heading:
    """θ_d (rad, wrapped to (-π, π]), θ̇_d (rad/s), θ̈_d (rad/s²), v_d (m/s), v̇_d (m/s²)."""

    theta: np.ndarray
    theta_dot: np.ndarray
    theta_ddot: np.ndarray
    v: np.ndarray
    v_dot: np.ndarray


def heading(path: PlanarPath, t, *, v_min: float = 1e-6) -> Heading:
    """The heading, speed and yaw rate a differential base needs to follow ``path``.

    Raises :class:`UndefinedHeadingError` if the path's speed falls below ``v_min`` (m/s)
    at some time in ``t`` (θ_d and θ̇_d are undefined where v_d = 0).
    """
    t = np.asarray(t, dtype=float)
    _, d1, d2, d3 = path.derivatives(t, 3)
    xd, yd = d1[..., 0], d1[..., 1]
    xdd, ydd = d2[..., 0], d2[..., 1]
    xddd, yddd = d3[..., 0], d3[..., 1]
    v = np.hypot(xd, yd)
    if np.any(v < v_min):
        flat = np.ravel(v)
        k = int(np.argmin(flat))
        tk = float(np.ravel(np.broadcast_to(t, v.shape))[k])
        raise UndefinedHeadingError(
            f"the base reference stops at t = {tk:.6g} s: its speed v_d = {flat[k]:.3g} m/s is below "
            f"{v_min:g} m/s (by {v_min - flat[k]:.3g} m/s), so the heading θ_d = atan2(ẏ_d, ẋ_d) and its "
            f"rate θ̇_d = (ẋ_d ÿ_d - ẍ_d ẏ_d)/v_d² are undefined there; a differential base needs a path "
            f"with v_d > 0 at all times (reparametrise it, or shift its time window)",
            t=tk, speed=float(flat[k]),
        )
    v2 = v * v
    cross = xd * ydd - xdd * yd
    dot = xd * xdd + yd * ydd
    theta_dot = cross / v2
    v_dot = dot / v
    theta_ddot = (xd * yddd - xddd * yd) / v2 - 2.0 * theta_dot * v_dot / v
    return Heading(np.arctan2(yd, xd), theta_dot, theta_ddot, v, v_dot)
